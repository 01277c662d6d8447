"""One run: :func:`fiber.simulate`, its observables, and the Parquet result it writes."""
