"""The model: parameters and their sources, constitutive laws, desmin content, protocols.

Nothing here knows about meshes, integrators or studies; every layer above reads it.
"""
