"""The config reference (reference/config.md), rendered from workflow/schemas/config.schema.yaml.

The schema is read generically (JSON Schema: ``$ref`` into ``definitions``/``$defs``, ``anyOf``/
``oneOf`` unions, ``enum``/``const``, bounds, ``default``, ``description``), so a schema
regenerated from other sources renders without an edit here. Every key gets a row: its type,
default, allowed values or range and description; a block used in several places (a shared
definition) gets its own table once.
"""

from pathlib import Path

import mkdocs_gen_files
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMA_PATH = "workflow/schemas/config.schema.yaml"
schema = yaml.safe_load((ROOT / SCHEMA_PATH).read_text())
DEFINITIONS = {**schema.get("definitions", {}), **schema.get("$defs", {})}
BASE_CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text()) or {}


def _ref_name(node: dict) -> str | None:
    ref = node.get("$ref")
    if ref is None and len(node.get("allOf", [])) == 1:  # pydantic wraps a $ref with siblings
        ref = node["allOf"][0].get("$ref")
    return ref.rsplit("/", 1)[-1] if ref else None


def _deref(node: dict) -> dict:
    """The node with its $ref's definition merged under its own keys."""
    name = _ref_name(node)
    if name is None:
        return node
    rest = {k: v for k, v in node.items() if k not in ("$ref", "allOf")}
    return {**_deref(DEFINITIONS[name]), **rest}


def _shared(node: dict) -> str | None:
    """The name of a shared object definition the node refers to (rendered once, linked)."""
    name = _ref_name(node)
    return name if name and _is_object(_deref(DEFINITIONS[name])) else None


def _is_object(node: dict) -> bool:
    types = node.get("type")
    return "properties" in node or types == "object" or (isinstance(types, list) and "object" in types)


def _alternatives(node: dict) -> list[dict]:
    return [_deref(n) for n in node.get("anyOf", node.get("oneOf", []))]


def _type(node: dict) -> str:
    shared = _shared(node)
    if shared:
        return f"[{shared}](#{shared.lower()})"
    node = _deref(node)
    if _alternatives(node):
        return " or ".join(dict.fromkeys(_type(n) for n in _alternatives(node)))
    if "const" in node:
        return type(node["const"]).__name__ if node["const"] is not None else "null"
    types = node.get("type", "any")
    types = types if isinstance(types, list) else [types]
    out = []
    for t in types:
        if t == "array":
            items = node.get("items", {})
            out.append(f"list of {_type(items)}" if items else "list")
        else:
            out.append(t)
    return " or ".join(out)


def _bounds(node: dict) -> list[str]:
    out = []
    lo = ("≥", node["minimum"]) if "minimum" in node else (">", node.get("exclusiveMinimum"))
    hi = ("≤", node["maximum"]) if "maximum" in node else ("<", node.get("exclusiveMaximum"))
    for sign, value in (lo, hi):
        if value is not None and not isinstance(value, bool):
            out.append(f"{sign} {value}")
    return out


def _allowed(node: dict) -> str:
    node = _deref(node)
    parts = []
    alternatives = [a for a in (_allowed(n) for n in _alternatives(node)) if a]
    if alternatives:
        parts.append(" or ".join(f"({a})" if ";" in a else a for a in alternatives))
    if "enum" in node:
        parts.append("one of " + ", ".join(f"`{v}`" for v in node["enum"]))
    if "const" in node:
        parts.append(f"`{node['const']}`")
    parts += _bounds(node)
    if node.get("type") == "array" or "items" in node:
        items = _deref(node.get("items", {}))
        inner = _allowed(items)
        if inner:
            parts.append(f"each {inner}")
        if "minItems" in node:
            parts.append(f"at least {node['minItems']} item{'s' if node['minItems'] != 1 else ''}")
        if "maxItems" in node:
            parts.append(f"at most {node['maxItems']} items")
        if node.get("uniqueItems"):
            parts.append("no repeats")
    if "pattern" in node:
        parts.append(f"matches `{node['pattern']}`")
    return "; ".join(parts)


def _default(node: dict, key_path: str) -> str:
    """The schema's default, else the value config/config.yaml sets (the workflow reads it
    first: ``configfile:`` in workflow/Snakefile)."""
    node = _deref(node)
    if "default" in node:
        return _literal(node["default"])
    value = BASE_CONFIG
    for part in key_path.split("."):
        if not isinstance(value, dict) or part not in value:
            return ""
        value = value[part]
    return "" if isinstance(value, dict) and value else f"{_literal(value)} (config.yaml)"


def _literal(value) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, width=10**6).strip()
    return f"`{text.removesuffix('...').strip()}`"


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _rows(node: dict, prefix: str, base: str, rows: list[str]) -> None:
    """Table rows of ``node``'s keys, named from ``prefix``; ``base`` is the dotted path of
    ``node`` in a whole config ("" for a shared definition, which has no single place)."""
    node = _deref(node)
    required = set(node.get("required", []))
    for key, child in node.get("properties", {}).items():
        name = f"{prefix}{key}"
        resolved = _deref(child)
        description = resolved.get("description", resolved.get("title", ""))
        if key in required:
            description = f"**required**. {description}"
        default = _default(child, f"{base}{name}") if base is not None else _default(child, "")
        rows.append(f"| `{name}` | {_type(child)} | {_cell(_allowed(child))} | {default} | "
                    f"{_cell(description)} |")
        if _is_object(resolved) and not _shared(child):
            _rows(resolved, f"{name}.", base, rows)
    extra = node.get("additionalProperties")
    if isinstance(extra, dict):
        rows.append(f"| `{prefix}<name>` | {_type(extra)} | {_cell(_allowed(extra))} |  | "
                    f"{_cell(extra.get('description', 'any key'))} |")


def _table(node: dict, prefix: str = "", base: str | None = "") -> str:
    rows = ["| key | type | allowed | default | description |", "|---|---|---|---|---|"]
    _rows(node, prefix, base, rows)
    return "\n".join(rows)


with mkdocs_gen_files.open("reference/config.md", "w") as fd:
    fd.write("# Configuration keys\n\n")
    fd.write(f"A workflow configuration (`config/config.yaml`, then the files passed with "
             f"`--configfile`, merged in order: later files win, nested blocks merge key by "
             f"key) is checked against `{SCHEMA_PATH}` before any job starts. This page is "
             f"generated from that schema: every key, its type, the values allowed, its "
             f"default and what it sets. The default is the schema's, else the value "
             f"`config/config.yaml` sets, marked (config.yaml); a block of the "
             f"[top-level keys](#top-level-keys) that config/config.yaml leaves out is off.\n\n")
    if schema.get("description"):
        fd.write(f"{schema['description']}\n\n")
    if schema.get("additionalProperties") is False:
        fd.write("A key that is not listed here is an error.\n\n")
    blocks = {k: v for k, v in schema.get("properties", {}).items()
              if _is_object(_deref(v)) and not _shared(v) and _deref(v).get("properties")}
    top = {**schema, "properties": {k: v for k, v in schema.get("properties", {}).items()
                                    if k not in blocks}}
    required = set(schema.get("required", []))
    fd.write("## Top-level keys\n\n" + _table(top) + "\n\n")
    fd.write("The blocks below: " + ", ".join(f"[`{k}`](#{k.lower()})" for k in blocks) + ".\n\n")
    for key, node in blocks.items():
        fd.write(f"## {key}\n\n")
        resolved = _deref(node)
        text = resolved.get("description", "")
        if key in required:
            text = f"Required. {text}"
        if text:
            fd.write(f"{_cell(text)}\n\n")
        fd.write(_table(resolved, base=f"{key}.") + "\n\n")
    for name, definition in DEFINITIONS.items():
        if _is_object(_deref(definition)):
            fd.write(f"## {name}\n\n")
            if definition.get("description"):
                fd.write(f"{_cell(definition['description'])}\n\n")
            fd.write(f"A shared block: the keys whose type is [{name}](#{name.lower()}) take "
                     f"these keys.\n\n")
            fd.write(_table(definition, base=None) + "\n\n")
