#!/usr/bin/env python3
"""Lays out and zips the vp4d Blender extension around a vp4d wheel.

    python bindings/blender/build_extension.py WHEEL OUT_DIR [--deps fetch|none|DIR]

WHEEL is the vp4d wheel (`maturin build --release` in bindings/python).
OUT_DIR receives `vp4d/` (the extension laid out: the add-on's modules,
`blender_manifest.toml`, `wheels/`) and `vp4d-<version>-<platform>.zip`,
the installable extension (manifest at the zip's root, as Blender's
"Install from Disk" wants it). The zip's path is printed last.

Blender installs an extension's wheels itself, without resolving their
dependencies, so the extension bundles what the vp4d package needs beside
numpy (which Blender ships): cffi (compiled, per platform) and pycparser.
`--deps fetch` (the default) downloads them with pip for the vp4d wheel's
platform and Blender's Python (3.11, Blender 4.2 to 5.0); `--deps DIR` takes
them from a folder of wheels; `--deps none` bundles the vp4d wheel alone
(for a Blender whose Python already has cffi).

Only the Python standard library (and pip for `--deps fetch`) is needed.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "vp4d_blender"
# Blender 4.2 to 5.0 embed CPython 3.11.
BLENDER_PYTHON = "3.11"
DEPENDENCIES = ["cffi", "pycparser"]
# Blender platform -> pip --platform tags that Blender's Python on it accepts.
PIP_PLATFORMS = {
    "linux-x64": ["manylinux_2_28_x86_64", "manylinux2014_x86_64"],
    "linux-arm64": ["manylinux_2_28_aarch64", "manylinux2014_aarch64"],
    "macos-arm64": ["macosx_11_0_arm64"],
    "macos-x64": ["macosx_10_13_x86_64", "macosx_10_9_x86_64"],
    "windows-x64": ["win_amd64"],
    "windows-arm64": ["win_arm64"],
}


def wheel_tags(wheel: Path) -> tuple[str, str, str]:
    """(distribution, version, platform tag) from a wheel's file name
    (`{dist}-{version}(-{build})?-{python}-{abi}-{platform}.whl`)."""
    parts = wheel.name[: -len(".whl")].split("-")
    if not wheel.name.endswith(".whl") or len(parts) not in (5, 6):
        raise SystemExit(f"error: {wheel}: not a wheel file name")
    return parts[0], parts[1], parts[-1]


def blender_platform(wheel_platform: str) -> str:
    """The Blender platform ("linux-x64", ...) of a wheel platform tag
    (the first one of a compressed tag set like `a.b`)."""
    tag = wheel_platform.split(".")[0]
    machine = {"x86_64": "x64", "amd64": "x64", "aarch64": "arm64", "arm64": "arm64"}
    if tag.startswith(("manylinux", "musllinux", "linux")):
        system = "linux"
    elif tag.startswith("macosx"):
        system = "macos"
    elif tag.startswith("win"):
        system = "windows"
    else:
        raise SystemExit(f"error: wheel platform {wheel_platform!r} is not one Blender runs on")
    arch = next((b for a, b in machine.items() if tag.endswith(a)), None)
    if arch is None:
        raise SystemExit(f"error: wheel platform {wheel_platform!r}: unknown machine")
    return f"{system}-{arch}"


def fetch_dependencies(platform: str, into: Path) -> list[Path]:
    """Downloads the dependency wheels for `platform` with pip (binary
    wheels only, through pip's cache)."""
    cmd = [sys.executable, "-m", "pip", "download", "-q", "--disable-pip-version-check", "--no-deps", "--only-binary=:all:"]
    cmd += ["--python-version", BLENDER_PYTHON, "--implementation", "cp", "--dest", str(into)]
    for tag in PIP_PLATFORMS[platform]:
        cmd += ["--platform", tag]
    subprocess.run(cmd + DEPENDENCIES, check=True)
    return sorted(into.glob("*.whl"))


def dependency_wheels(deps: str, platform: str, scratch: Path) -> list[Path]:
    if deps == "none":
        return []
    if deps == "fetch":
        found = fetch_dependencies(platform, scratch)
    else:
        found = sorted(Path(deps).glob("*.whl"))
    chosen = []
    for name in DEPENDENCIES:
        match = [w for w in found if wheel_tags(w)[0].lower().replace("_", "-") == name]
        match = [w for w in match if wheel_tags(w)[2] == "any" or blender_platform(wheel_tags(w)[2].split(".")[-1]) == platform]
        if not match:
            raise SystemExit(f"error: no {name} wheel for {platform} in {deps}")
        chosen.append(match[-1])
    return chosen


def manifest_text(version: str, platform: str, wheels: list[str]) -> str:
    """The source manifest with the package's version and the bundled
    wheels and platform filled in."""
    text = (SOURCE / "blender_manifest.toml").read_text()
    text, n = re.subn(r'(?m)^version = "[^"]*"$', f'version = "{version}"', text)
    assert n == 1, "the source manifest has one version line"
    listed = ",\n".join(f'  "./wheels/{w}"' for w in wheels)
    return text.rstrip("\n") + f'\nplatforms = ["{platform}"]\nwheels = [\n{listed},\n]\n'


def build(wheel: Path, out_dir: Path, deps: str = "fetch") -> Path:
    """Lays out `out_dir/vp4d` and writes the extension zip; returns its path."""
    dist, version, wheel_platform = wheel_tags(wheel)
    if dist != "vp4d":
        raise SystemExit(f"error: {wheel.name} is not a vp4d wheel")
    platform = blender_platform(wheel_platform)
    stage = out_dir / "vp4d"
    if stage.exists():
        shutil.rmtree(stage)
    (stage / "wheels").mkdir(parents=True)
    for src in sorted(SOURCE.glob("*.py")):
        shutil.copy2(src, stage / src.name)
    with tempfile.TemporaryDirectory() as scratch:
        bundled = [wheel, *dependency_wheels(deps, platform, Path(scratch))]
        for w in bundled:
            shutil.copy2(w, stage / "wheels" / w.name)
    (stage / "blender_manifest.toml").write_text(manifest_text(version, platform, [w.name for w in bundled]))

    archive = out_dir / f"vp4d-{version}-{platform}.zip"
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as z:
        for path in sorted(stage.rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts:
                z.write(path, path.relative_to(stage).as_posix())
    return archive


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("wheel", type=Path, help="the vp4d wheel")
    ap.add_argument("out_dir", type=Path, help="where the extension folder and zip go")
    ap.add_argument("--deps", default="fetch", help="fetch (pip download, default), none, or a folder of wheels")
    args = ap.parse_args()
    if not args.wheel.is_file():
        raise SystemExit(f"error: {args.wheel}: no such file")
    args.out_dir.mkdir(parents=True, exist_ok=True)
    print(build(args.wheel.resolve(), args.out_dir.resolve(), args.deps))


if __name__ == "__main__":
    main()
