"""The store of resumable parts: finished chunks of a sweep kept on disk in ``OUT.parts/`` until
the NetCDF file is complete, so that an interrupted run resumes where it stopped."""

from __future__ import annotations

import datetime as _dt
import json
import shutil
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InputError
from ..io.files import atomic_write
from .spec import PARTS_FORMAT, SweepSpec
from .variables import shape, variables

__all__ = ["Parts", "utc_now"]


class Parts:
    """The sidecar folder ``OUT.parts/``: a manifest (spec hash) and one .npz per finished chunk,
    each written atomically, so a killed run leaves only whole chunks."""

    def __init__(self, out: Path, spec: SweepSpec, restart: bool):
        self.folder = out.with_name(out.name + ".parts")
        self.manifest = self.folder / "manifest.json"
        self.spec = spec
        if self.folder.exists():
            old = self._read_manifest()
            if old is not None and old.get("spec_hash") != spec.hash and not restart:
                raise InputError(
                    f"{self.folder} holds partial results of a different sweep spec (hash "
                    f"{str(old.get('spec_hash'))[:12]}, this spec {spec.hash[:12]}, from {old.get('source')!r}): "
                    "rerun with --restart (restart=True) to discard them, or choose another output path")
            if restart or old is None or old.get("format") != PARTS_FORMAT:
                self._discard()
        if not self.manifest.exists():
            self.folder.mkdir(parents=True, exist_ok=True)
            with atomic_write(self.manifest) as fh:
                json.dump({"format": PARTS_FORMAT, "spec_hash": spec.hash, "n_variants": spec.n_variants,
                           "source": spec.source, "airspring_version": __version__,
                           "created": utc_now()}, fh, indent=2)

    def _read_manifest(self) -> dict | None:
        try:
            return json.loads(self.manifest.read_text())
        except (OSError, ValueError):  # missing, or not JSON: not a manifest
            return None

    def _discard(self) -> None:
        ours = [p for p in self.folder.iterdir()
                if not (p.name == "manifest.json" or p.name.startswith(("part-", ".part-", ".manifest.json.")))]
        if ours:
            raise InputError(f"{self.folder} exists but is not a sweep's parts folder (it holds "
                             f"{ours[0].name}): move it away or choose another output path")
        shutil.rmtree(self.folder)

    def load(self) -> list[dict[str, np.ndarray]]:
        """Every readable part (unreadable ones are deleted and so recomputed)."""
        shapes = {v.name: shape(self.spec, v) for v in variables(self.spec)}
        parts, seen = [], set()
        for p in sorted(self.folder.glob("part-*.npz")):
            try:
                with np.load(p, allow_pickle=False) as z:
                    part = {k: z[k] for k in z.files}
                idx = part["index"]
                if (idx.min() < 0 or idx.max() >= self.spec.n_variants or seen.intersection(idx.tolist())
                        or any(part[k].shape != (len(idx),) for k in ("status", "message", "run"))
                        or any(part[k].shape != (len(idx),) + sh for k, sh in shapes.items())):
                    raise ValueError("indices out of range or repeated, or arrays of the wrong shape")
            except Exception:  # a damaged file (any error reading it): recompute its variants
                p.unlink(missing_ok=True)
                continue
            seen.update(idx.tolist())
            parts.append(part)
        for tmp in self.folder.glob(".part-*"):  # temporaries of a killed run
            tmp.unlink(missing_ok=True)
        return parts

    def save(self, part: dict[str, np.ndarray]) -> None:
        idx = part["index"]
        path = self.folder / f"part-{int(idx[0]):09d}-{len(idx):06d}.npz"
        with atomic_write(path, "wb") as fh:
            np.savez(fh, **part)

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def utc_now() -> str:
    """The time now (UTC), ISO 8601 to the second, for the manifest and the results."""
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
