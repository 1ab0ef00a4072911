"""Generate the C source of the cffi API-mode extension zener._core from zener.h.

Run by CMake at build time: ``python gen_cffi.py zener.h _core.c``.  The header
is the cdef; its preprocessor lines are dropped because cffi's parser does not
take them.
"""
import sys

import cffi


def cdef_from_header(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("#"))


def main(header_path: str, out_path: str) -> None:
    with open(header_path, encoding="utf-8") as f:
        header = f.read()
    ffi = cffi.FFI()
    ffi.cdef(cdef_from_header(header))
    ffi.set_source("zener._core", '#include "zener.h"')
    ffi.emit_c_code(out_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
