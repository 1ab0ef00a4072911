"""Generate the C source of the cffi API-mode extension zener._core from zener.h.

Run by CMake at build time: ``python tools/gen_cffi.py csrc/zener.h _core.c``.  The
header is the cdef; its preprocessor lines are dropped, and with them what stands
between ``#ifdef __cplusplus`` and its ``#endif`` (the ``extern "C"`` braces), because
cffi's parser takes neither.
"""
import sys

import cffi

CPLUSPLUS_ONLY = "#ifdef __cplusplus"


def cdef_from_header(text: str) -> str:
    kept, in_cplusplus = [], False
    for line in text.splitlines():
        directive = line.strip()
        if directive == CPLUSPLUS_ONLY:
            in_cplusplus = True
        elif in_cplusplus and directive.startswith("#endif"):
            in_cplusplus = False
        elif not in_cplusplus and not directive.startswith("#"):
            kept.append(line)
    return "\n".join(kept)


def main(header_path: str, out_path: str) -> None:
    with open(header_path, encoding="utf-8") as f:
        header = f.read()
    ffi = cffi.FFI()
    ffi.cdef(cdef_from_header(header))
    ffi.set_source("zener._core", '#include "zener.h"')
    ffi.emit_c_code(out_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
