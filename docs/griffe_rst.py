"""A griffe extension: the package's reST-flavoured docstrings rendered as Markdown.

The docstrings are prose with Sphinx roles (``:class:`~fiber.x.Y```, ``:func:`run_one```) and
doctest blocks, without field lists. mkdocstrings renders Markdown, so before parsing each
docstring:

- a role whose target is a documented object of the package becomes an autorefs link
  (``[Y][fiber.x.Y]``), resolved in the docstring's own scope as Python would resolve the name;
  a target outside the package or private stays inline code;
- a doctest block (``>>>`` lines and their output) becomes a ``pycon`` code block, without its
  ``# doctest:`` directives (they steer the doctest runner, not the reader).

A link to an object that is not rendered would make the strict build fail, so only public
objects under the package are linked.
"""

from __future__ import annotations

import re

import griffe

DIRECTIVE = re.compile(r"\s+# doctest:.*$")
ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|obj|exc|const):`(~?)\.?([\w.]+)(\(\))?`")
PACKAGE = "fiber"


def _lazy_exports() -> dict[str, str]:
    """The package's public names imported on first use (``fiber.Result`` ->
    ``fiber.run.result.Result``): griffe cannot see them as members of the package."""
    import fiber

    return {name: f"{PACKAGE}.{module}.{name}" for name, module in fiber._EXPORTS.items()}


class RestructuredTextProse(griffe.Extension):
    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs) -> None:
        if pkg.path != PACKAGE:
            return
        self.pkg = pkg
        self.exports = _lazy_exports()
        self._walk(pkg)

    def _walk(self, obj: griffe.Object) -> None:
        if obj.docstring is not None:
            text = _doctest_fences(obj.docstring.value)
            obj.docstring.value = ROLE.sub(lambda m: self._role(obj, m), text)
        for member in obj.members.values():
            if not member.is_alias:
                self._walk(member)

    def _role(self, scope: griffe.Object, match: re.Match) -> str:
        short, target, call = match.group(1), match.group(2), match.group(3) or ""
        shown = (target.rsplit(".", 1)[-1] if short else target) + call
        path = self._resolve(scope, target)
        return f"[`{shown}`][{path}]" if path else f"`{shown}`"

    def _resolve(self, scope: griffe.Object, target: str) -> str | None:
        """The canonical path of ``target`` as seen from ``scope``, if it is rendered."""
        target = self.exports.get(target, target)
        first, _, rest = target.partition(".")
        candidates = [target] if first == PACKAGE else []
        try:
            base = scope.resolve(first)
            candidates.append(base + (f".{rest}" if rest else ""))
        except (griffe.NameResolutionError, ValueError):
            pass
        for path in candidates:
            obj = self._lookup(path)
            if obj is not None:
                return obj.path
        return None

    def _lookup(self, path: str) -> griffe.Object | None:
        if not path.startswith(f"{PACKAGE}.") and path != PACKAGE:
            return None
        obj: griffe.Object | griffe.Alias = self.pkg
        for part in path.split(".")[1:]:
            try:
                obj = obj.members[part]
            except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
                return None
        if obj.is_alias:
            try:
                obj = obj.final_target
            except (griffe.AliasResolutionError, griffe.CyclicAliasError):
                return None
        if not obj.path.startswith(PACKAGE):
            return None
        # rendered pages show public objects only (the mkdocstrings filter "!^_")
        if any(part.startswith("_") for part in obj.path.split(".")):
            return None
        return obj


def _doctest_fences(text: str) -> str:
    """Doctest blocks (a ``>>>`` line and what follows up to a blank line) as pycon fences."""
    out: list[str] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].lstrip().startswith(">>>"):
            indent = lines[i][: len(lines[i]) - len(lines[i].lstrip())]
            block = []
            while i < len(lines) and lines[i].strip():
                block.append(DIRECTIVE.sub("", lines[i]))
                i += 1
            out += [f"{indent}```pycon", *block, f"{indent}```"]
        else:
            out.append(lines[i])
            i += 1
    return "\n".join(out)
