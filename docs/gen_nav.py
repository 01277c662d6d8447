"""The site's navigation (SUMMARY.md, read by mkdocs-literate-nav), from the pages present.

The sections and their order are the site's plan; within a section the planned pages come
first, in the planned order, then any other page of its folder by name. A planned page that
does not exist (yet) is left out instead of failing the strict build, and a new page needs no
edit here. The generated references (API, CLI, config) and the executed examples are built
before this script runs, in the same build.
"""

import re
from pathlib import Path

import mkdocs_gen_files

DOCS = Path(__file__).resolve().parent
GENERATED = {"reference/cli.md": "Command line", "reference/config.md": "Configuration keys"}

# (section title, folder, planned pages in order); "" is the top level
PLAN = [
    ("Getting started", "getting-started",
     ["install.md", "reproduction.md", "first-simulation.md", "edit-and-rerun.md"]),
    ("How-to guides", "how-to",
     ["slurm.md", "recover-after-a-crash.md", "run-a-study.md", "add-a-parameter-set.md",
      "add-an-experiment-or-study.md", "read-results-in-pandas.md"]),
    ("Reference", "reference", ["api/", "cli.md", "config.md", "result-file.md", "model/"]),
    ("Explanation", "explanation",
     ["model.md", "numerics.md", "reproduction.md", "conjectures.md", "injury.md", "evidence/"]),
    ("Results", "results", ["index.md", "paper.md", "scale.md", "eccentric.md", "global.md"]),
    # the examples by file name, the gallery's table of their run times last
    ("Examples", "examples", []),
]
# pages put at the end of their section
LAST = {"mg_execution_times.md"}
# the model reference's entries in the order of their families (m-01.md, ..., p-01.md, ...)
MODEL_FAMILIES = "mpngse"


def _exists(path: str) -> bool:
    return path in GENERATED or (DOCS / path).is_file()


def _title(path: str) -> str:
    if path in GENERATED:
        return GENERATED[path]
    for line in (DOCS / path).read_text(encoding="utf-8").splitlines():
        if line.startswith("# "):
            return line[2:].strip()
        # mkdocs-gallery pages open with front matter and HTML before their title
    name = Path(path).stem if Path(path).stem != "index" else Path(path).parent.name
    return name.replace("-", " ").replace("_", " ").capitalize()


def _api_lines(indent: str) -> list[str]:
    """The generated API pages (docs/gen_api.py) as a tree of packages and modules."""
    pages = sorted(f.src_uri for f in mkdocs_gen_files.FilesEditor.current().files
                   if f.src_uri.startswith("reference/api/") and f.src_uri.endswith(".md"))
    tree = mkdocs_gen_files.Nav()
    for page in pages:
        parts = tuple(page.removeprefix("reference/api/").removesuffix(".md").split("/"))
        tree[parts[:-1] if parts[-1] == "index" else parts] = page
    return [indent + line.rstrip("\n") for line in tree.build_literate_nav()]


def _model_key(name: str) -> tuple:
    match = re.fullmatch(r"([a-z])-(\d+)\.md", name)
    if name == "index.md":
        return (-1, 0, name)
    if match and match.group(1) in MODEL_FAMILIES:
        return (MODEL_FAMILIES.index(match.group(1)), int(match.group(2)), name)
    return (len(MODEL_FAMILIES), 0, name)


def _section(title: str, folder: str, planned: list[str]) -> list[str]:
    body = _folder_lines(folder, planned)
    if not body:
        return []
    head = f"- [{title}]({folder}/index.md)" if _exists(f"{folder}/index.md") else f"- {title}"
    return [head, *body]


def _folder_lines(folder: str, planned: list[str]) -> list[str]:
    lines = []
    names = list(planned)
    directory = DOCS / folder
    on_disk = sorted(p.name for p in directory.glob("*.md")) if directory.is_dir() else []
    names += [n for n in on_disk if n not in names]
    names.sort(key=lambda n: n in LAST)  # stable: the planned order otherwise
    for name in names:
        path = f"{folder}/{name}"
        if name == "index.md":
            continue  # the section's own page
        if name.endswith("/"):
            sub = path.rstrip("/")
            if sub == "reference/api":
                lines += ["    - Python API", *_api_lines("        ")]
                continue
            pages = sorted((p.name for p in (DOCS / sub).glob("*.md")), key=_model_key) \
                if (DOCS / sub).is_dir() else []
            if not pages:
                continue
            index = f"{sub}/index.md"
            lines.append(f"    - [{_title(index)}]({index})" if "index.md" in pages
                         else f"    - {sub.rsplit('/', 1)[-1].capitalize()}")
            lines += [f"        - [{_title(f'{sub}/{p}')}]({sub}/{p})" for p in pages if p != "index.md"]
        elif _exists(path):
            lines.append(f"    - [{_title(path)}]({path})")
    return lines


summary = ["- [Home](index.md)"]
for title, folder, planned in PLAN:
    summary += _section(title, folder, planned)
with mkdocs_gen_files.open("SUMMARY.md", "w") as fd:
    fd.write("\n".join(summary) + "\n")
