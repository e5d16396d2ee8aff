"""The FMU cache: every FMU buzzsim builds on demand (`buzzsim cosim`, TOML ``build = ...``),
built once into a folder keyed by a hash of its inputs and reused.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from cosim.export.fmu_build import FMU_SCRIPTS, FMU_SOURCES_DIR, build_fmu
from solver.errors import ConfigError


def cached_fmu(
    kind: str,
    cache_dir: str | Path,
    *,
    parameters: Mapping[str, Any] | None = None,
    resources: Mapping[str, str | Path] | None = None,
) -> Path:
    """The FMU `build_fmu` would make, built once into `cache_dir` and reused.

    The file name is a hash of the slave script, `slave_base.py`, the building modules (the
    patched modelDescription, the status layer's C source), the pythonfmu version, the
    parameters and the resource files, so a changed input builds a new FMU.
    """
    from pythonfmu import __version__ as pythonfmu_version

    from cosim.export import fmi, fmu_build, pythonfmu_shim
    from cosim.export.native_build import TEMPLATES_DIR

    if kind not in FMU_SCRIPTS:
        raise ConfigError(f"FMU kind {kind!r} is not known: choose one of {sorted(FMU_SCRIPTS)}")
    digest = hashlib.sha256()
    builders = [Path(m.__file__) for m in (fmi, fmu_build, pythonfmu_shim)]
    for source in (
        FMU_SOURCES_DIR / FMU_SCRIPTS[kind],
        FMU_SOURCES_DIR / "slave_base.py",
        FMU_SOURCES_DIR / fmu_build.REQUIREMENT_MODULE,
        *builders,
        TEMPLATES_DIR / pythonfmu_shim.SHIM_SOURCE,
    ):
        digest.update(source.read_bytes())
    digest.update(pythonfmu_version.encode())
    digest.update(json.dumps(dict(parameters or {}), sort_keys=True, default=str).encode())
    for name, source in sorted((resources or {}).items()):
        if not Path(source).is_file():
            raise ConfigError(f"resource {name!r}: file {str(source)!r} does not exist")
        digest.update(name.encode())
        digest.update(Path(source).read_bytes())
    return _built_once(
        Path(cache_dir) / f"{kind}-{digest.hexdigest()[:16]}.fmu",
        lambda part: build_fmu(kind, part, parameters=parameters, resources=resources),
    )


def cached_native_rom_fmu(
    model: str | Path, cache_dir: str | Path, *, compiler: str | None = None
) -> Path:
    """The native C ROM FMU of a trained ROM file (`cosim.export.native_rom.build_native_rom_fmu`,
    `buzzsim fmu build rom --native`), built once into `cache_dir` and reused.

    The file name is a hash of the model file, the C templates and the generating modules.
    """
    from cosim.export import native_rom

    model = Path(model)
    if not model.is_file():
        raise ConfigError(f"ROM model file {str(model)!r} does not exist")
    return _built_once(
        Path(cache_dir) / f"rom-native-{_native_digest(native_rom, model)}.fmu",
        lambda part: native_rom.build_native_rom_fmu(model, part, compiler=compiler),
    )


def cached_native_hinge_fmu(cache_dir: str | Path, *, compiler: str | None = None) -> Path:
    """The native C hinge FMU (`cosim.export.native_hinge.build_native_hinge_fmu`, `buzzsim
    fmu build hinge --native`) with its default parameters, built once into `cache_dir`."""
    from cosim.export import native_hinge

    return _built_once(
        Path(cache_dir) / f"hinge-native-{_native_digest(native_hinge)}.fmu",
        lambda part: native_hinge.build_native_hinge_fmu(part, compiler=compiler),
    )


def _native_digest(generator: Any, *inputs: Path) -> str:
    """Hash of a native FMU's generating module, the C build module and templates, and its
    input files: a change to any of them builds a new FMU."""
    from cosim.export import native_build

    digest = hashlib.sha256()
    generators = [Path(generator.__file__), Path(native_build.__file__)]
    for source in [*generators, *sorted(native_build.TEMPLATES_DIR.glob("*.[ch]")), *inputs]:
        digest.update(source.read_bytes())
    return digest.hexdigest()[:16]


def _built_once(path: Path, build: Callable[[Path], Path]) -> Path:
    """`path` if it exists, else build(part) beside it and rename: safe with parallel runs."""
    if not path.is_file():
        part = path.with_name(f"{path.stem}-{os.getpid()}.fmu")
        build(part)
        part.replace(path)
    return path


def default_cache_dir() -> Path:
    """Where `buzzsim cosim` keeps the FMUs it builds: $BUZZSIM_CACHE or ~/.cache/buzzsim."""
    root = os.environ.get("BUZZSIM_CACHE") or Path.home() / ".cache" / "buzzsim"
    return Path(root) / "fmus"
