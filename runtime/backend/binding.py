"""ctypes binding of the generated library, checked against ``generated/MANIFEST.json``.

At load time the binding checks that the library is the one the committed generated code
describes: ``casadi_int`` and ``casadi_real`` sizes, and for every function of the manifest the
number, names and dense shapes of its inputs and outputs and its work sizes. Any difference
raises :class:`LibraryError` naming the library's path and saying to rebuild it.

Each :class:`CFunction` owns persistent float64 buffers and prebuilt pointer tables: a call
copies nothing; callers write inputs in place (``f.inp["x"][:] = ...``) and read outputs from
``f.out[...]``. Matrix buffers are column-major (CasADi's order), exposed as Fortran-ordered
views of the right shape.

A :class:`Library` belongs to the thread that loaded it: its functions' buffers and work memory
are shared by every call, and a C call runs without the GIL, so two threads calling at once would
mix their inputs, work and outputs. A call from another thread raises :class:`LibraryError`; each
thread loads its own (:func:`load`).
"""

from __future__ import annotations

import ctypes
import json
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from runtime import paths
from runtime.errors import LibraryError

GENERATED = paths.GENERATED

_dp = ctypes.POINTER(ctypes.c_double)
_ip = ctypes.POINTER(ctypes.c_longlong)
Array = npt.NDArray[np.float64]


def read_manifest(generated: Path = GENERATED) -> dict[str, Any]:
    """The manifest written by ``codegen.generate``."""
    path = generated / "MANIFEST.json"
    try:
        return dict(json.loads(path.read_text()))
    except FileNotFoundError as exc:
        raise LibraryError(f"{path} not found: run 'make generate'") from exc


class CFunction:
    """One generated function with its persistent buffers.

    ``inp[name]`` / ``out[name]`` are numpy arrays of the declared shapes (vectors 1-D, matrices
    2-D column-major views). :meth:`call` runs the C function and raises on a nonzero return.
    """

    def __init__(self, lib: ctypes.CDLL, spec: dict[str, Any], lib_path: Path, thread: int | None = None) -> None:
        self.name: str = spec["name"]
        self._path = lib_path
        #: the thread whose calls these buffers serve (see the module docstring)
        self._thread = threading.get_ident() if thread is None else thread
        self._fn = getattr(lib, self.name)
        self._fn.argtypes = [ctypes.POINTER(_dp), ctypes.POINTER(_dp), _ip, _dp, ctypes.c_int]
        self._fn.restype = ctypes.c_int
        self._buffers: list[Array] = []
        self._out_index = {io["name"]: i for i, io in enumerate(spec["outputs"])}
        self.inp: dict[str, Array] = {}
        self.out: dict[str, Array] = {}
        arg = (_dp * max(spec["sz_arg"], 1))()
        res = (_dp * max(spec["sz_res"], 1))()
        for table, ios, store in ((arg, spec["inputs"], self.inp), (res, spec["outputs"], self.out)):
            for i, io in enumerate(ios):
                nrow, ncol = io["shape"]
                buf = np.zeros(nrow * ncol, dtype=np.float64)
                self._buffers.append(buf)
                table[i] = buf.ctypes.data_as(_dp)
                store[io["name"]] = buf if ncol == 1 else buf.reshape((nrow, ncol), order="F")
        self._arg, self._res = arg, res
        self._out_buffers = self._buffers[len(spec["inputs"]):]
        self._iw = np.zeros(max(spec["sz_iw"], 1), dtype=np.int64)
        self._w = np.zeros(max(spec["sz_w"], 1), dtype=np.float64)
        self._iw_p = self._iw.ctypes.data_as(_ip)
        self._w_p = self._w.ctypes.data_as(_dp)
        checkout = getattr(lib, self.name + "_checkout")
        checkout.restype = ctypes.c_int
        self._mem = int(checkout())
        self._release = getattr(lib, self.name + "_release")
        self._release.argtypes = [ctypes.c_int]

    def call(self) -> None:
        """Evaluate with the current input buffers into the output buffers."""
        if threading.get_ident() != self._thread:
            raise LibraryError(f"{self.name} of {self._path} called from a thread other than the one that loaded "
                               "it: its buffers and work memory serve one thread's calls; load a library per "
                               "thread (runtime.backend.binding.load)")
        if self._fn(self._arg, self._res, self._iw_p, self._w_p, self._mem):
            raise LibraryError(f"{self.name} in {self._path} returned a nonzero status")

    def call_into(self, **outputs: Array) -> None:
        """:meth:`call` with the named outputs written straight into the given arrays instead of
        ``out[name]`` (which keeps its values): each a writeable C-contiguous float64 array with as
        many elements as the output, in the output's column-major order. A flight's histories land
        in the result arrays without a second pass over them."""
        keep = []
        try:
            for name, a in outputs.items():
                i = self._out_index.get(name)
                if i is None:
                    raise KeyError(f"{self.name} has no output '{name}'; outputs: {list(self.out)}")
                why = ("its dtype is not float64" if a.dtype != np.float64 else
                       "it is not C-contiguous" if not a.flags.c_contiguous else
                       "it is read-only" if not a.flags.writeable else
                       f"it has {a.size} elements" if a.size != self.out[name].size else "")
                if why:
                    raise ValueError(f"{self.name} output '{name}' needs a writeable C-contiguous float64 array of "
                                     f"{self.out[name].size} elements: {why}")
                keep.append(i)
                self._res[i] = a.ctypes.data_as(_dp)
            self.call()
        finally:
            for i in keep:  # an element read from the table would alias it: restore from the buffers
                self._res[i] = self._out_buffers[i].ctypes.data_as(_dp)

    def __call__(self, **inputs: Any) -> dict[str, Array]:
        """Convenience: copy the given inputs in, call, return copies of the outputs."""
        for k, v in inputs.items():
            if k not in self.inp:
                raise KeyError(f"{self.name} has no input '{k}'; inputs: {list(self.inp)}")
            self.inp[k][...] = np.asarray(v, dtype=np.float64).reshape(self.inp[k].shape, order="F")
        self.call()
        return {k: v.copy() for k, v in self.out.items()}

    def close(self) -> None:
        """Release the CasADi memory slot this function checked out."""
        self._release(self._mem)


class Library:
    """The loaded ``libhgv.so`` with every function of the manifest, checked.

    Parameters
    ----------
    path:
        the shared library (default :func:`runtime.paths.library`).
    generated:
        the folder of the manifest and C source it must match (default ``generated/``).
    """

    def __init__(self, path: Path | None = None, generated: Path = GENERATED) -> None:
        self.path = Path(path) if path is not None else paths.library()
        #: the folder of the C it was compiled from (its manifest, hgv.c)
        self.generated = Path(generated)
        #: the thread that loaded it, whose calls alone it serves (see the module docstring)
        self.thread = threading.get_ident()
        self.manifest = read_manifest(generated)
        if not self.path.exists():
            raise LibraryError(f"{self.path} not found: build it with 'make build'")
        self._check_build_record(generated)
        try:
            self._lib = ctypes.CDLL(str(self.path))
        except OSError as exc:
            raise LibraryError(f"cannot load {self.path} ({exc}): rebuild it with 'make build'") from exc
        self._check_abi()
        self.functions: dict[str, CFunction] = {}
        for spec in self.manifest["functions"]:
            self._check_function(spec)
            getattr(self._lib, spec["name"] + "_incref")()
            self.functions[spec["name"]] = CFunction(self._lib, spec, self.path, self.thread)

    def __getitem__(self, name: str) -> CFunction:
        try:
            return self.functions[name]
        except KeyError:
            raise LibraryError(f"{self.path} has no function '{name}'; it has {sorted(self.functions)}") from None

    def _stale(self, what: str) -> LibraryError:
        return LibraryError(f"{self.path} does not match generated/ ({what}): rebuild it with 'make build'")

    def _check_build_record(self, generated: Path) -> None:
        from codegen.build import intact, recorded_source

        got = recorded_source(self.path)
        if got is None:
            raise self._stale(f"no valid build record {self.path.name}.json")
        if got != self.manifest["files"]["hgv.c"]:
            raise self._stale("built from another hgv.c")
        if not intact(self.path):  # mapped, a truncated library kills the process (SIGBUS)
            raise self._stale(f"its bytes are not the ones {self.path.name}.json records (truncated, or replaced "
                              "since it was built)")

    def _check_abi(self) -> None:
        for sym, want in (("hgv_casadi_int_size", ctypes.sizeof(ctypes.c_longlong)),
                          ("hgv_casadi_real_size", ctypes.sizeof(ctypes.c_double))):
            fn = getattr(self._lib, sym, None)
            if fn is None:
                raise self._stale(f"no symbol {sym}")
            fn.restype = ctypes.c_int
            if fn() != want:
                raise self._stale(f"{sym}() = {fn()}, the binding expects {want}")

    def _check_function(self, spec: dict[str, Any]) -> None:
        name = spec["name"]
        lib = self._lib
        if not hasattr(lib, name):
            raise self._stale(f"no function {name}")
        n_in, n_out = getattr(lib, name + "_n_in"), getattr(lib, name + "_n_out")
        n_in.restype = n_out.restype = ctypes.c_longlong
        if n_in() != len(spec["inputs"]) or n_out() != len(spec["outputs"]):
            raise self._stale(f"{name} has {n_in()} inputs/{n_out()} outputs, manifest "
                              f"{len(spec['inputs'])}/{len(spec['outputs'])}")
        for kind, ios in (("in", spec["inputs"]), ("out", spec["outputs"])):
            name_f = getattr(lib, f"{name}_name_{kind}")
            name_f.restype, name_f.argtypes = ctypes.c_char_p, [ctypes.c_longlong]
            sp_f = getattr(lib, f"{name}_sparsity_{kind}")
            sp_f.restype, sp_f.argtypes = _ip, [ctypes.c_longlong]
            for i, io in enumerate(ios):
                got_name = (name_f(i) or b"").decode()
                if got_name != io["name"]:
                    raise self._stale(f"{name} {kind}put {i} is '{got_name}', manifest '{io['name']}'")
                sp = sp_f(i)
                shape, dense = [int(sp[0]), int(sp[1])], int(sp[2]) == 1
                if shape != list(io["shape"]) or not dense:
                    raise self._stale(f"{name} {kind}put '{io['name']}' is {shape} "
                                      f"{'dense' if dense else 'sparse'}, manifest {io['shape']} dense")
        work = getattr(lib, name + "_work")
        sizes = [ctypes.c_longlong() for _ in range(4)]
        work.restype = ctypes.c_int
        if work(*(ctypes.byref(s) for s in sizes)):
            raise self._stale(f"{name}_work failed")
        got = [s.value for s in sizes]
        want = [spec["sz_arg"], spec["sz_res"], spec["sz_iw"], spec["sz_w"]]
        if got != want:
            raise self._stale(f"{name} work sizes {got}, manifest {want}")


#: The libraries this thread loaded, by (library path, generated folder), each with the state of
#: the files it was checked against (:func:`_files_state`): one thread's calls share one library.
_LOADED = threading.local()


def _files_state(lib_path: Path, generated: Path) -> tuple[tuple[int, int, int] | None, ...]:
    """(inode, modification time, size) of the library, its build record and the manifest (None
    for a file that is not there): what a library loaded before was checked against."""
    from codegen.build import sidecar

    out: list[tuple[int, int, int] | None] = []
    for p in (lib_path, sidecar(lib_path), generated / "MANIFEST.json"):
        try:
            st = p.stat()
        except OSError:
            out.append(None)
            continue
        out.append((st.st_ino, st.st_mtime_ns, st.st_size))
    return tuple(out)


def load(path: Path | None = None, generated: Path = GENERATED, auto_build: bool = False) -> Library:
    """Load the library; with ``auto_build`` first (re)build it if missing or built from another source.

    Rebuilding goes through ``codegen.build`` (the compiler, never CasADi's generator). The library
    this thread loaded before from the same files, unchanged since (the library, its build record
    and the manifest: the same inode, modification time and size), is returned again instead of
    being loaded and checked anew (4-5 ms, most of a flight's time): its functions' buffers then
    serve every flight of this thread, each writing its inputs before its call.
    """
    lib_path = Path(path) if path is not None else paths.library()
    key = (str(lib_path), str(generated))
    loaded: dict[tuple[str, str], tuple[tuple[Any, ...], Library]] = _LOADED.__dict__.setdefault("libs", {})
    got = loaded.get(key)
    if got is not None and got[0] == _files_state(lib_path, generated):
        return got[1]
    if auto_build:
        from codegen.build import build_library, is_current

        if not is_current(lib_path, read_manifest(generated)["files"]["hgv.c"]):
            print(f"building {lib_path} from {generated / 'hgv.c'}", file=sys.stderr)
            build_library(generated, lib_path)
    state = _files_state(lib_path, generated)
    lib = Library(lib_path, generated)
    loaded[key] = (state, lib)
    return lib
