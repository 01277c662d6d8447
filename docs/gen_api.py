"""The API reference: one page per module of src/fiber, rendered from its docstrings.

Run by mkdocs-gen-files at build time; the pages exist only in the build (docs/gen_nav.py lists
them in the navigation), so a new module needs no edit here.
"""

from pathlib import Path

import mkdocs_gen_files

SRC = Path(__file__).resolve().parents[1] / "src"
OUT = Path("reference/api")

for source in sorted(SRC.glob("fiber/**/*.py")):
    parts = source.relative_to(SRC).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
        page = OUT.joinpath(*parts, "index.md")
    else:
        page = OUT.joinpath(*parts).with_suffix(".md")
    if any(part.startswith("_") for part in parts):
        continue
    identifier = ".".join(parts)
    with mkdocs_gen_files.open(page, "w") as fd:
        fd.write(f"::: {identifier}\n")
        if identifier == "fiber":
            # the package's public names are imported on first use, so griffe does not see
            # them as members: list them with a link to where each is documented
            import fiber

            fd.write("\n## Public names\n\n`import fiber` gives these names:\n\n"
                     "| name | defined in |\n|---|---|\n")
            for name in sorted(fiber._EXPORTS):
                module = f"fiber.{fiber._EXPORTS[name]}"
                shown = f"[`fiber.{name}`][{module}.{name}]" if not name.startswith("_") \
                    else f"`fiber.{name}`"
                where = f"`{module}`" if "._" in module else f"[`{module}`][{module}]"
                fd.write(f"| {shown} | {where} |\n")
