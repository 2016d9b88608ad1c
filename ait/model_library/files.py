"""Where the model library lives, and how one of its files is read: strict YAML plus ``extends``.

A file may start from another of its kind (``extends: NAME``): the base's fields, then the file's
own on top. Mappings merge key by key, lists of named entries (grasps, links, scene instances) merge
entry by entry by name, anything else is replaced. Shared parts that are no object or scene on their
own live in files whose names start with ``_``. Every merged value remembers the file it came from,
so that an error names the file to fix, not the file that happened to be loaded.
"""

import os
from pathlib import Path

import yaml

from ait.model_library.fields import Document, ModelLibraryError, Origin, child_path

LIBRARY_ENV_VAR = "AIT_MODEL_LIBRARY"
REPO_LIBRARY = Path(__file__).resolve().parents[2] / "model_library"


def library_folder(library: str | Path | None = None) -> Path:
    """The library to read: ``library`` if given, else ``$AIT_MODEL_LIBRARY``, else the repo's."""
    return Path(library or os.environ.get(LIBRARY_ENV_VAR) or REPO_LIBRARY).resolve()


def names(folder: Path, kind: str) -> tuple[str, ...]:
    """The loadable names of one kind ("objects" or "scenes"): its files but the shared parts."""
    return tuple(sorted(path.stem for path in (folder / kind).glob("*.yaml")
                        if not path.name.startswith("_")))


def read_document(folder: Path, kind: str, name: str) -> Document:
    """The file ``kind/name.yaml`` with its ``extends`` chain merged in."""
    path = folder / kind / f"{name}.yaml"
    known = names(folder, kind)
    if name not in known:
        raise ModelLibraryError(path, "", f"no such {kind[:-1]} (known: {', '.join(known) or 'none'})")
    origins: dict[str, Origin] = {}
    return Document(_merged(folder / kind, name, origins, ()), path, origins)


def _merged(folder: Path, name: str, origins: dict[str, Origin], chain: tuple[str, ...]) -> dict:
    path = folder / f"{name}.yaml"
    data = _read_yaml(path)
    base = data.pop("extends", None)
    if base is None:
        return _merge(None, data, "", (path, ""), origins)
    if not isinstance(base, str) or not (folder / f"{base}.yaml").is_file():
        raise ModelLibraryError(path, "extends", f"no file {base!r} beside it to extend")
    if base in chain + (name,):
        raise ModelLibraryError(path, "extends", f"circular: {' -> '.join(chain + (name, base))}")
    return _merge(_merged(folder, base, origins, chain + (name,)), data, "", (path, ""), origins)


def _merge(base, over, path: str, origin: Origin, origins: dict[str, Origin]):
    """``over``, written at ``origin``, laid on ``base`` at field ``path`` of the merged data;
    ``origins`` learns where every value of ``over`` was written."""
    origins[path] = origin
    file, written_at = origin
    if isinstance(over, dict):
        merged = dict(base) if isinstance(base, dict) else {}
        for key, value in over.items():
            merged[key] = _merge(merged.get(key), value, child_path(path, key),
                                 (file, child_path(written_at, key)), origins)
        return merged
    if isinstance(over, list):
        by_name = _is_named_list(base) and _is_named_list(over)
        merged = list(base) if by_name else []
        index = {entry["name"]: i for i, entry in enumerate(merged)}
        for j, entry in enumerate(over):
            i = index.get(entry["name"]) if by_name else None
            if i is None:
                i = len(merged)
                merged.append(None)
            merged[i] = _merge(merged[i], entry, child_path(path, i),
                               (file, child_path(written_at, j)), origins)
        return merged
    return over


def _is_named_list(value) -> bool:
    return isinstance(value, list) and all(isinstance(entry, dict) and "name" in entry for entry in value)


def _read_yaml(path: Path) -> dict:
    try:
        data = yaml.load(path.read_text(), Loader=_StrictLoader)
    except OSError as exc:
        raise ModelLibraryError(path, "", f"cannot read: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = f"line {mark.line + 1}: {exc.problem}" if mark else str(exc)
        raise ModelLibraryError(path, "", f"not valid YAML: {problem}") from None
    if not isinstance(data, dict):
        raise ModelLibraryError(path, "", "must be a mapping of field names to values")
    return data


class _StrictLoader(yaml.SafeLoader):
    """Refuses duplicate keys, which plain YAML resolves silently by keeping the last; keys merged in
    from an anchor (``<<: *base``) may be overridden, as intended."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)
