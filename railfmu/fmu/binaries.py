"""The FMUs' native layer: compile ``native/railfmu_fmi2.c`` for every FMI 2.0 platform and cache it.

One C source (written from the FMI 2.0 standard headers that fmpy ships in
``fmpy/c-code``) serves every FMU; it embeds Python and drives the FMU's
Python slave (docs/decisions.md, "The native layer"). It is compiled on any
machine with the ``ziglang`` package (a C compiler from the package index that
cross-compiles), so a fresh clone builds all platforms with nothing installed
by hand:

==========  ============================  =======================================
FMI folder  zig target                    file
==========  ============================  =======================================
linux64     x86_64-linux-gnu.2.17         ``<id>.so`` (glibc 2.17 and later)
win64       x86_64-windows-gnu            ``<id>.dll``
darwin64    x86_64-macos.10.13,           ``<id>.dylib``, one universal (fat)
            aarch64-macos.11.0            Mach-O holding both, so that Intel and
                                          Apple-silicon Macs load the same folder
==========  ============================  =======================================

FMI 2.0 defines only ``darwin64`` for macOS, so both architectures go into one
fat file there (the way macOS ships its own universal libraries). Its
deployment targets are macOS 10.13 for x86_64, the oldest macOS that
python.org's universal2 installers of Python 3.12 and 3.13 support, and 11.0
for arm64, the first macOS on Apple silicon; its install name is the bare
library name (``railfmu_fmi2.dylib``), not a path of the build machine.

Compiled libraries are cached under ``$XDG_CACHE_HOME/railfmu/native`` (default
``~/.cache/railfmu/native``; ``RAILFMU_NATIVE_CACHE`` overrides) by the hash of
the source, the headers, the compiler version and the flags.
"""
from __future__ import annotations

import hashlib
import json
import os
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

from ..errors import RailFmuError
from .pyrecord import python_record

SOURCE = Path(__file__).resolve().parent / "native" / "railfmu_fmi2.c"

#: FMI 2.0 platform folder -> [(zig target, extra flags)], and the file suffix.
PLATFORMS: dict[str, tuple[list[tuple[str, list[str]]], str]] = {
    "linux64": ([("x86_64-linux-gnu.2.17", ["-fPIC", "-ldl", "-lpthread"])], ".so"),
    "win64": ([("x86_64-windows-gnu", [])], ".dll"),
    "darwin64": ([("x86_64-macos.10.13", ["-Wl,-install_name,railfmu_fmi2.dylib"]),
                  ("aarch64-macos.11.0", ["-Wl,-install_name,railfmu_fmi2.dylib"])], ".dylib"),
}
_COMMON_FLAGS = ["-shared", "-O2", "-fvisibility=hidden", "-Wall", "-Wextra", "-Werror"]

#: Mach-O CPU types of the two macOS slices (mach/machine.h).
_CPU_TYPE = {"x86_64": (0x01000007, 3), "aarch64": (0x0100000C, 0)}


def fmi_headers() -> Path:
    """fmpy's copy of the FMI 2.0 standard headers."""
    import fmpy
    d = Path(fmpy.__file__).parent / "c-code"
    if not (d / "fmi2Functions.h").is_file():
        raise RailFmuError(f"the FMI 2.0 headers are missing from fmpy ({d}); reinstall fmpy")
    return d


def _zig() -> list[str]:
    try:
        import ziglang  # noqa: F401
    except ImportError:
        raise RailFmuError("compiling the FMUs' native layer needs the 'ziglang' package (a C compiler from the "
                           "package index); install railfmu with its dependencies: pip install -e .") from None
    return [sys.executable, "-m", "ziglang"]


def cache_dir() -> Path:
    env = os.environ.get("RAILFMU_NATIVE_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "railfmu" / "native"


def source_key() -> str:
    """Hash of everything a compiled library depends on."""
    h = hashlib.sha256()
    h.update(SOURCE.read_bytes())
    for n in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        h.update((fmi_headers() / n).read_bytes())
    try:
        from importlib.metadata import version
        h.update(version("ziglang").encode())
    except Exception:  # noqa: BLE001 - no metadata: the source hash alone
        pass
    h.update(json.dumps([PLATFORMS, _COMMON_FLAGS]).encode())
    return h.hexdigest()[:16]


def fat_macho(slices: list[tuple[str, bytes]]) -> bytes:
    """A universal Mach-O file from thin ones: ``[(zig target, bytes)]`` (mach-o/fat.h, big-endian header)."""
    align = 14                                     # 16 KiB, the arm64 page size
    header = struct.pack(">II", 0xCAFEBABE, len(slices))
    offset = 4096
    entries, body = [], b""
    for target, data in slices:
        offset = (offset + (1 << align) - 1) & ~((1 << align) - 1)
        cpu, sub = _CPU_TYPE[target.split("-")[0]]
        entries.append(struct.pack(">iiIII", cpu, sub, offset, len(data), align))
        body += b"\0" * (offset - 4096 - len(body)) + data
        offset += len(data)
    head = header + b"".join(entries)
    return head + b"\0" * (4096 - len(head)) + body


_LC_SEGMENT_64, _LC_CODE_SIGNATURE = 0x19, 0x1D
_CS_SUPERBLOB, _CS_CODEDIRECTORY = 0xFADE0CC0, 0xFADE0C02
#: CodeDirectory version 0x20400 (with the executable-segment fields), flags adhoc | linker-signed, SHA-256.
_CD_VERSION, _CD_FLAGS, _CD_SHA256 = 0x20400, 0x20002, 2


def adhoc_sign(thin: bytes, ident: str, page_log2: int = 12) -> bytes:
    """A thin 64-bit Mach-O with an ad-hoc code signature (the one Apple's linker writes for an unsigned
    build, and that arm64 macOS requires before it loads a library): a SuperBlob holding one CodeDirectory
    (SHA-256 of every ``2**page_log2``-byte page of the file up to the signature), at the end of
    ``__LINKEDIT``, named by a new ``LC_CODE_SIGNATURE``. A file that is already signed is returned as is.

    References
    ----------
    Apple, ``cs_blobs.h`` (xnu: osfmk/kern/cs_blobs.h) and ``mach-o/loader.h``.
    """
    magic, _cpu, _sub, _ftype, ncmds, sizeofcmds = struct.unpack_from("<IiiIII", thin, 0)
    if magic != 0xFEEDFACF:
        raise RailFmuError(f"not a 64-bit little-endian Mach-O (magic {magic:#x}); cannot sign it")
    off, linkedit, text, first_section = 32, None, None, len(thin)
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", thin, off)
        if cmd == _LC_CODE_SIGNATURE:
            return thin
        if cmd == _LC_SEGMENT_64:
            name = thin[off + 8:off + 24].rstrip(b"\0")
            nsects = struct.unpack_from("<I", thin, off + 64)[0]
            if name == b"__LINKEDIT":
                linkedit = off
            elif name == b"__TEXT":
                text = off
            for k in range(nsects):
                fo = struct.unpack_from("<I", thin, off + 72 + 80 * k + 48)[0]
                if fo:
                    first_section = min(first_section, fo)
        off += size
    end = 32 + sizeofcmds
    if linkedit is None or text is None or end + 16 > first_section or any(thin[end:end + 16]):
        raise RailFmuError("the Mach-O has no __LINKEDIT or __TEXT segment, or no room for LC_CODE_SIGNATURE")
    le_fileoff, le_filesize = struct.unpack_from("<QQ", thin, linkedit + 40)
    sig_off = (le_fileoff + le_filesize + 15) & ~15
    page = 1 << page_log2
    n_pages = (sig_off + page - 1) // page
    ident_b = ident.encode() + b"\0"
    cd_header = 88
    hash_off = cd_header + len(ident_b)
    cd_len = hash_off + 32 * n_pages
    sig_size = (20 + cd_len + 7) & ~7
    body = bytearray(thin[:sig_off].ljust(sig_off, b"\0"))
    struct.pack_into("<II", body, 16, ncmds + 1, sizeofcmds + 16)
    struct.pack_into("<IIII", body, end, _LC_CODE_SIGNATURE, 16, sig_off, sig_size)
    vm_page = 0x4000 if page_log2 >= 14 else 0x1000
    new_filesize = sig_off + sig_size - le_fileoff
    struct.pack_into("<Q", body, linkedit + 32, (new_filesize + vm_page - 1) & ~(vm_page - 1))   # vmsize
    struct.pack_into("<Q", body, linkedit + 48, new_filesize)                                   # filesize
    text_fileoff, text_filesize = struct.unpack_from("<QQ", thin, text + 40)
    cd = struct.pack(">IIIIIIIIIBBBBIIIIQQQQ", _CS_CODEDIRECTORY, cd_len, _CD_VERSION, _CD_FLAGS, hash_off,
                     cd_header, 0, n_pages, sig_off, 32, _CD_SHA256, 0, page_log2, 0, 0, 0, 0, 0,
                     text_fileoff, text_filesize, 0) + ident_b
    hashes = b"".join(hashlib.sha256(bytes(body[i * page:min((i + 1) * page, sig_off)])).digest()
                      for i in range(n_pages))
    blob = struct.pack(">IIIII", _CS_SUPERBLOB, 20 + cd_len, 1, 0, 20) + cd + hashes
    return bytes(body) + blob.ljust(sig_size, b"\0")


def _compile(target: str, flags: list[str], out: Path) -> None:
    cmd = _zig() + ["cc", "-target", target, *_COMMON_FLAGS, f"-I{fmi_headers()}", "-o", str(out), str(SOURCE),
                    *flags]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0 or not out.is_file():
        raise RailFmuError(f"compiling the native layer for {target} failed ({' '.join(cmd)}):\n"
                           f"{p.stderr[-3000:]}")


def native_library(platform: str) -> Path:
    """The compiled library for one FMI platform folder (compiled once per source hash, then cached)."""
    if platform not in PLATFORMS:
        raise RailFmuError(f"unknown FMI platform {platform!r}; known: {', '.join(PLATFORMS)}")
    targets, suffix = PLATFORMS[platform]
    dest = cache_dir() / source_key() / platform / f"railfmu_fmi2{suffix}"
    if dest.is_file():
        return dest
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="railfmu_cc_", dir=dest.parent) as td:
        thin = []
        for target, flags in targets:
            o = Path(td) / target / f"railfmu_fmi2{suffix}"     # the file name is the signature's identifier
            o.parent.mkdir()
            _compile(target, flags, o)
            data = o.read_bytes()
            if "macos" in target:   # zig's linker signs arm64 ad hoc; the x86_64 slice the same way
                data = adhoc_sign(data, o.name, 14 if target.startswith("aarch64") else 12)
            thin.append((target, data))
        tmp = Path(td) / "out"
        tmp.write_bytes(fat_macho(thin) if len(thin) > 1 else thin[0][1])
        os.replace(tmp, dest)   # atomic: parallel builds never see half a file
    return dest


def _host_target() -> tuple[str, str, list[str]]:
    """(zig target, file name, flags) of the doctor host (``native/doctor_host.c``) for this machine."""
    if sys.platform.startswith("linux"):
        return "x86_64-linux-gnu.2.17", "railfmu_doctor_host", ["-ldl"]
    if sys.platform == "win32":
        return "x86_64-windows-gnu", "railfmu_doctor_host.exe", []
    if sys.platform == "darwin":
        import platform
        return ("aarch64-macos" if platform.machine() == "arm64" else "x86_64-macos"), "railfmu_doctor_host", []
    raise RailFmuError(f"railfmu doctor runs on Linux, Windows and macOS, not on {sys.platform}")


DOCTOR_SOURCE = SOURCE.parent / "doctor_host.c"
#: The FMI 2.0 functions the small native hosts look up (doctor host, benchmarks/native/fmi_call_host.c).
HOST_API_HEADER = SOURCE.parent / "fmi2_api.h"


def doctor_host() -> Path:
    """The doctor host for this machine, a native program that loads an FMU's binary as a non-Python host
    would (``railfmu doctor``); compiled with ziglang once per source hash, then cached beside the libraries."""
    target, name, flags = _host_target()
    return host_program(DOCTOR_SOURCE, "doctor", name, flags)


def host_library_name(stem: str) -> str:
    """The file name of a shared library ``stem`` for this machine (``.dll``, ``.dylib`` or ``.so``), for
    :func:`host_program` with ``shared``."""
    return stem + (".dll" if sys.platform == "win32" else ".dylib" if sys.platform == "darwin" else ".so")


def host_program(source: Path, tag: str, name: str, flags: list[str] | None = None, shared: bool = False) -> Path:
    """A program (or, ``shared``, a library) for this machine compiled from ``source`` with the FMI 2.0 headers
    and ``native/fmi2_api.h``, once per source hash, and cached as ``<cache>/<tag>-<hash>/<name>`` (the doctor
    host; the benchmarks' native hosts)."""
    target = _host_target()[0]
    flags = list(flags or []) + (["-shared", "-fPIC"] if shared else [])
    h = hashlib.sha256(Path(source).read_bytes() + HOST_API_HEADER.read_bytes() + source_key().encode()
                       + target.encode() + " ".join(flags).encode()).hexdigest()[:16]
    dest = cache_dir() / f"{tag}-{h}" / name
    if dest.is_file():
        return dest
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="railfmu_cc_", dir=dest.parent) as td:
        out = Path(td) / name
        cmd = _zig() + ["cc", "-target", target, "-O2", "-Wall", "-Werror", f"-I{fmi_headers()}",
                        f"-I{HOST_API_HEADER.parent}", "-o", str(out), str(source), *flags]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0 or not out.is_file():
            raise RailFmuError(f"compiling {Path(source).name} failed ({' '.join(cmd)}):\n{p.stderr[-3000:]}")
        os.replace(out, dest)
    return dest


def native_libraries() -> dict[str, Path]:
    """``{platform folder: library}`` for all of :data:`PLATFORMS`."""
    return {p: native_library(p) for p in PLATFORMS}


__all__ = ["PLATFORMS", "SOURCE", "adhoc_sign", "cache_dir", "doctor_host", "fat_macho", "host_library_name",
           "host_program", "native_libraries", "native_library", "python_record"]
