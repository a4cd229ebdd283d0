/* railfmu_fmi2.c: the native layer of every railfmu FMU (FMI 2.0 co-simulation).
 *
 * One source for all FMUs and all platforms (linux64, win64, darwin64). It embeds Python and drives
 * the FMU's Python slave (a pythonfmu.Fmi2Slave subclass, railfmu.fmu.adapter.ModelSlave) through the
 * slave's methods: the constructor (instance_name, resources, visible), setup_experiment,
 * enter_initialization_mode, exit_initialization_mode, do_step, terminate, get_/set_real, integer,
 * boolean, string, _get_fmu_state, _set_fmu_state, _fmu_state_to_bytes, _fmu_state_from_bytes, and
 * the slave's log_queue (LogMsg objects with status, category, msg).
 *
 * Rules it keeps (docs/decisions.md, "The native layer"):
 * - libpython is never linked: it is loaded at run time. If the process already has an initialised
 *   Python (a Python host: fmpy, libcosimpy, ecospy), that interpreter is used; otherwise one library is
 *   loaded with global symbols, in this order: RAILFMU_PYTHON, the one recorded in
 *   resources/railfmu_native.json, a search of the usual names; it is initialised once and the GIL is
 *   released right after. Site directories go only with their own Python ("which Python" below), and
 *   every instantiation says which interpreter, site directories and kernels are in use.
 * - Paths reach Python as bytes (POSIX; os.fsdecode there) or UTF-8 strings (Windows), whatever the locale.
 * - The FMI 2.0 co-simulation state machine is enforced: a call in a state it is not allowed in returns
 *   fmi2Error with a message naming the call and the state.
 * - Every call into Python holds the GIL (PyGILState_Ensure/Release).
 * - Python is never finalised by this library: nothing runs at unload or exit.
 * - Return values: None or True -> fmi2OK, False from do_step -> fmi2Discard, an int -> that status
 *   (at most fmi2Error); a Python exception -> fmi2Error with its text sent to the logger. fmi2Fatal
 *   only when no usable interpreter can be had.
 * - Messages of status warning and above always reach the logger; ok-level messages only when
 *   logging is on.
 * - fmuResourceLocation is decoded as a file URI (percent-encoding, localhost, drive letters).
 * - fmi2GetReal and fmi2SetReal of the inputs, states and outputs are served from the slave's value
 *   buffer (slave.native_layout(): a float64 array and, per value reference, its slot) without calling
 *   into Python and without the GIL, where the slave's methods would only read or write that buffer:
 *   getters in stepComplete and terminated, setters of inputs in stepComplete. Every other call, and any
 *   call that names another variable or a bad argument, takes the slave's methods (their checks and
 *   messages).
 * - fmi2DoStep runs the model's step as a C function, with no Python and without the GIL, where the slave
 *   offers one (slave.native_step(): its address, the arrays it reads, the buffer slot of the FMU's time):
 *   asked after each doStep that went to the slave's do_step, used for the doSteps that follow until any
 *   other call takes the slave's methods. A step it declines (a communication point off the FMU's time, a
 *   step size that is not finite and > 0, a non-finite input, or the function's own refusal: an input out
 *   of the model's range, a diverging state, a non-finite output; it then has written nothing) goes to
 *   do_step, which gives today's message and status.
 *
 * Only functions of the CPython C API whose signature has been the same from 3.8 to 3.14 are used,
 * resolved by name through function pointers.
 */
#if !defined(_WIN32) && !defined(__APPLE__)
#  define _GNU_SOURCE   /* dladdr */
#endif
#include <float.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>

#include "fmi2Functions.h"

#ifdef _WIN32
#  define WIN32_LEAN_AND_MEAN
#  include <windows.h>
#  include <psapi.h>
#  define PLATFORM "win64"
typedef HMODULE libhandle;
#else
#  include <dlfcn.h>
#  include <pthread.h>
#  ifdef __APPLE__
#    define PLATFORM "darwin64"
#  else
#    define PLATFORM "linux64"
#  endif
typedef void *libhandle;
#endif

/* ------------------------------------------------------------------ the Python C API, by pointer */
typedef struct py_object PyObject;   /* opaque */
typedef ptrdiff_t Py_ssize_t;

static struct {
    int (*IsInitialized)(void);
    void (*InitializeEx)(int);
    void (*SetPythonHome)(const wchar_t *);          /* optional (deprecated since 3.11) */
    wchar_t *(*DecodeLocale)(const char *, size_t *);
    void *(*EvalSaveThread)(void);
    int (*GILEnsure)(void);
    void (*GILRelease)(int);
    int (*RunSimpleStringFlags)(const char *, void *);
    PyObject *(*ImportModule)(const char *);
    PyObject *(*GetAttrString)(PyObject *, const char *);
    PyObject *(*Call)(PyObject *, PyObject *, PyObject *);
    PyObject *(*TupleNew)(Py_ssize_t);
    int (*TupleSetItem)(PyObject *, Py_ssize_t, PyObject *);
    PyObject *(*ListNew)(Py_ssize_t);
    int (*ListSetItem)(PyObject *, Py_ssize_t, PyObject *);
    Py_ssize_t (*ListSize)(PyObject *);
    PyObject *(*ListGetItem)(PyObject *, Py_ssize_t);
    int (*ListSetSlice)(PyObject *, Py_ssize_t, Py_ssize_t, PyObject *);
    int (*ListInsert)(PyObject *, Py_ssize_t, PyObject *);
    Py_ssize_t (*SequenceSize)(PyObject *);
    PyObject *(*SequenceGetItem)(PyObject *, Py_ssize_t);
    int (*SequenceContains)(PyObject *, PyObject *);
    PyObject *(*DictNew)(void);
    PyObject *(*DictGetItemString)(PyObject *, const char *);
    int (*DictSetItemString)(PyObject *, const char *, PyObject *);
    PyObject *(*FloatFromDouble)(double);
    double (*FloatAsDouble)(PyObject *);
    PyObject *(*LongFromLong)(long);
    long (*LongAsLong)(PyObject *);
    void *(*LongAsVoidPtr)(PyObject *);
    PyObject *(*BoolFromLong)(long);
    int (*IsTrue)(PyObject *);
    PyObject *(*UnicodeDecodeUTF8)(const char *, Py_ssize_t, const char *);
    PyObject *(*UnicodeDecodeFSDefault)(const char *);
    const char *(*UnicodeAsUTF8AndSize)(PyObject *, Py_ssize_t *);
    PyObject *(*UnicodeAsEncodedString)(PyObject *, const char *, const char *);
    PyObject *(*Str)(PyObject *);
    PyObject *(*BytesFromStringAndSize)(const char *, Py_ssize_t);
    int (*BytesAsStringAndSize)(PyObject *, char **, Py_ssize_t *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrFetch)(PyObject **, PyObject **, PyObject **);
    void (*ErrNormalize)(PyObject **, PyObject **, PyObject **);
    void (*ErrClear)(void);
    void (*IncRef)(PyObject *);
    void (*DecRef)(PyObject *);
    PyObject *(*SysGetObject)(const char *);
    int (*SysSetObject)(const char *, PyObject *);
    PyObject *None, *True, *False;
} py;

static int py_ready = 0;            /* 1: the table is filled and the interpreter is initialised */
static char py_problem[3000] = "";  /* why it is not, for every later fmi2Instantiate */

#ifdef _WIN32
static SRWLOCK init_lock = SRWLOCK_INIT;
static void lock(void) { AcquireSRWLockExclusive(&init_lock); }
static void unlock(void) { ReleaseSRWLockExclusive(&init_lock); }
#else
static pthread_mutex_t init_lock = PTHREAD_MUTEX_INITIALIZER;
static void lock(void) { pthread_mutex_lock(&init_lock); }
static void unlock(void) { pthread_mutex_unlock(&init_lock); }
#endif

/* ------------------------------------------------------------------ small helpers */
static char *dup_str(const char *s) {
    size_t n = strlen(s ? s : "") + 1;
    char *d = (char *)malloc(n);
    if (d) memcpy(d, s ? s : "", n);
    return d;
}

#ifdef _WIN32
static wchar_t *widen(const char *utf8) {
    int n = MultiByteToWideChar(CP_UTF8, 0, utf8, -1, NULL, 0);
    wchar_t *w = (wchar_t *)malloc(sizeof(wchar_t) * (n > 0 ? n : 1));
    if (!w) return NULL;
    if (n <= 0) { w[0] = 0; return w; }
    MultiByteToWideChar(CP_UTF8, 0, utf8, -1, w, n);
    return w;
}
#endif

static FILE *open_utf8(const char *path) {
#ifdef _WIN32
    wchar_t *w = widen(path);
    FILE *f = w ? _wfopen(w, L"rb") : NULL;
    free(w);
    return f;
#else
    return fopen(path, "rb");
#endif
}

static char *read_file(const char *path) {
    FILE *f = open_utf8(path);
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *buf = (char *)malloc(cap);
    while (buf) {
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (k == 0) break;
        if (cap - n < 2) {
            char *b2 = (char *)realloc(buf, cap * 2);
            if (!b2) { free(buf); buf = NULL; break; }
            buf = b2;
            cap *= 2;
        }
    }
    fclose(f);
    if (buf) buf[n] = 0;
    return buf;
}

static void put_utf8(char **o, unsigned cp) {
    char *p = *o;
    if (cp < 0x80) *p++ = (char)cp;
    else if (cp < 0x800) { *p++ = (char)(0xC0 | (cp >> 6)); *p++ = (char)(0x80 | (cp & 0x3F)); }
    else if (cp < 0x10000) {
        *p++ = (char)(0xE0 | (cp >> 12)); *p++ = (char)(0x80 | ((cp >> 6) & 0x3F));
        *p++ = (char)(0x80 | (cp & 0x3F));
    } else {
        *p++ = (char)(0xF0 | (cp >> 18)); *p++ = (char)(0x80 | ((cp >> 12) & 0x3F));
        *p++ = (char)(0x80 | ((cp >> 6) & 0x3F)); *p++ = (char)(0x80 | (cp & 0x3F));
    }
    *o = p;
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The string value of the first "key": "..." in a JSON text (malloc'd), or NULL. Enough for the flat
 * file the build writes (railfmu/fmu/build.py); handles the JSON escapes, \uXXXX with surrogates. */
static char *json_string(const char *text, const char *key) {
    if (!text) return NULL;
    size_t kl = strlen(key);
    const char *p = text;
    while ((p = strchr(p, '"')) != NULL) {
        if (strncmp(p + 1, key, kl) == 0 && p[1 + kl] == '"') {
            const char *q = p + kl + 2;
            while (*q == ' ' || *q == '\t' || *q == '\r' || *q == '\n') q++;
            if (*q != ':') { p++; continue; }
            q++;
            while (*q == ' ' || *q == '\t' || *q == '\r' || *q == '\n') q++;
            if (*q != '"') return NULL;
            q++;
            char *out = (char *)malloc(strlen(q) * 2 + 8), *o = out;
            if (!out) return NULL;
            while (*q && *q != '"') {
                if (*q != '\\') { *o++ = *q++; continue; }
                q++;
                switch (*q) {
                case 'n': *o++ = '\n'; q++; break;
                case 't': *o++ = '\t'; q++; break;
                case 'r': *o++ = '\r'; q++; break;
                case 'b': *o++ = '\b'; q++; break;
                case 'f': *o++ = '\f'; q++; break;
                case 'u': {
                    /* exactly four hex digits, or the text is malformed: stop at what was read */
                    unsigned cp = 0;
                    int i;
                    for (i = 1; i <= 4 && hexval(q[i]) >= 0; i++) cp = cp * 16 + (unsigned)hexval(q[i]);
                    if (i != 5) { free(out); return NULL; }
                    q += 5;
                    if (cp >= 0xD800 && cp < 0xDC00 && q[0] == '\\' && q[1] == 'u') {
                        unsigned lo = 0;
                        for (i = 2; i <= 5 && hexval(q[i]) >= 0; i++) lo = lo * 16 + (unsigned)hexval(q[i]);
                        if (i != 6 || lo < 0xDC00 || lo > 0xDFFF) { free(out); return NULL; }
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                        q += 6;
                    }
                    put_utf8(&o, cp);
                    break;
                }
                default: if (*q) *o++ = *q++;
                }
            }
            *o = 0;
            return out;
        }
        p++;
    }
    return NULL;
}

/* fmuResourceLocation (a file URI, or a plain path from lenient hosts) -> a local path (malloc'd). */
static char *uri_to_path(const char *uri) {
    const char *p = uri ? uri : "";
    if (strncmp(p, "file:", 5) == 0) {
        p += 5;
        if (strncmp(p, "///", 3) == 0) p += 2;                       /* file:///path */
        else if (strncmp(p, "//localhost/", 12) == 0) p += 11;       /* file://localhost/path */
        else if (strncmp(p, "//", 2) == 0) p += 0;                   /* file://host/share (UNC) */
    }
    char *out = (char *)malloc(strlen(p) + 1), *o = out;
    if (!out) return NULL;
    for (; *p; p++) {
        if (*p == '%' && hexval(p[1]) >= 0 && hexval(p[2]) >= 0) {
            *o++ = (char)(hexval(p[1]) * 16 + hexval(p[2]));
            p += 2;
        } else {
            *o++ = *p;
        }
    }
    *o = 0;
#ifdef _WIN32
    /* /C:/dir -> C:/dir */
    if (out[0] == '/' && out[1] && out[2] == ':') memmove(out, out + 1, strlen(out));
#endif
    size_t n = strlen(out);
    while (n > 1 && (out[n - 1] == '/' || out[n - 1] == '\\')) out[--n] = 0;
    return out;
}

/* ------------------------------------------------------------------ finding and starting Python */
static libhandle py_lib = NULL;

static void *sym(const char *name) {
#ifdef _WIN32
    return (void *)GetProcAddress(py_lib, name);
#else
    return py_lib ? dlsym(py_lib, name) : dlsym(RTLD_DEFAULT, name);
#endif
}

#define NEED(field, name) if (!(*(void **)&py.field = sym(name))) { missing = name; goto fail; }

static int resolve_api(void) {
    const char *missing = NULL;
    NEED(IsInitialized, "Py_IsInitialized") NEED(InitializeEx, "Py_InitializeEx")
    NEED(EvalSaveThread, "PyEval_SaveThread") NEED(GILEnsure, "PyGILState_Ensure")
    NEED(GILRelease, "PyGILState_Release") NEED(RunSimpleStringFlags, "PyRun_SimpleStringFlags")
    NEED(ImportModule, "PyImport_ImportModule") NEED(GetAttrString, "PyObject_GetAttrString")
    NEED(Call, "PyObject_Call") NEED(TupleNew, "PyTuple_New") NEED(TupleSetItem, "PyTuple_SetItem")
    NEED(ListNew, "PyList_New") NEED(ListSetItem, "PyList_SetItem") NEED(ListSize, "PyList_Size")
    NEED(ListGetItem, "PyList_GetItem") NEED(ListSetSlice, "PyList_SetSlice") NEED(ListInsert, "PyList_Insert")
    NEED(SequenceSize, "PySequence_Size") NEED(SequenceGetItem, "PySequence_GetItem")
    NEED(SequenceContains, "PySequence_Contains") NEED(DictNew, "PyDict_New") NEED(DictGetItemString, "PyDict_GetItemString")
    NEED(DictSetItemString, "PyDict_SetItemString") NEED(FloatFromDouble, "PyFloat_FromDouble")
    NEED(FloatAsDouble, "PyFloat_AsDouble") NEED(LongFromLong, "PyLong_FromLong") NEED(LongAsLong, "PyLong_AsLong")
    NEED(LongAsVoidPtr, "PyLong_AsVoidPtr")
    NEED(BoolFromLong, "PyBool_FromLong") NEED(IsTrue, "PyObject_IsTrue")
    NEED(UnicodeDecodeUTF8, "PyUnicode_DecodeUTF8") NEED(UnicodeDecodeFSDefault, "PyUnicode_DecodeFSDefault")
    NEED(UnicodeAsUTF8AndSize, "PyUnicode_AsUTF8AndSize")
    NEED(UnicodeAsEncodedString, "PyUnicode_AsEncodedString") NEED(Str, "PyObject_Str")
    NEED(BytesFromStringAndSize, "PyBytes_FromStringAndSize") NEED(BytesAsStringAndSize, "PyBytes_AsStringAndSize")
    NEED(ErrOccurred, "PyErr_Occurred") NEED(ErrFetch, "PyErr_Fetch") NEED(ErrNormalize, "PyErr_NormalizeException")
    NEED(ErrClear, "PyErr_Clear") NEED(IncRef, "Py_IncRef") NEED(DecRef, "Py_DecRef")
    NEED(SysGetObject, "PySys_GetObject") NEED(SysSetObject, "PySys_SetObject")
    NEED(None, "_Py_NoneStruct") NEED(True, "_Py_TrueStruct") NEED(False, "_Py_FalseStruct")
    *(void **)&py.SetPythonHome = sym("Py_SetPythonHome");
    *(void **)&py.DecodeLocale = sym("Py_DecodeLocale");
    return 1;
fail:
    snprintf(py_problem, sizeof py_problem, "the Python library lacks the function %s", missing);
    return 0;
}

/* A Python already in the process (the host's), or NULL. */
static libhandle python_in_process(void) {
#ifdef _WIN32
    HMODULE mods[1024];
    DWORD need = 0;
    if (!K32EnumProcessModules(GetCurrentProcess(), mods, sizeof mods, &need)) return NULL;
    for (DWORD i = 0; i < need / sizeof(HMODULE) && i < 1024; i++) {
        char name[MAX_PATH];
        if (!K32GetModuleBaseNameA(GetCurrentProcess(), mods[i], name, MAX_PATH)) continue;
        if (_stricmp(name, "python3.dll") == 0) continue;   /* the stable-ABI forwarder */
        if (GetProcAddress(mods[i], "Py_IsInitialized") && GetProcAddress(mods[i], "PyGILState_Ensure"))
            return mods[i];
    }
    return NULL;
#else
    void *self = dlopen(NULL, RTLD_NOW);
    if (self && dlsym(RTLD_DEFAULT, "Py_IsInitialized") && dlsym(RTLD_DEFAULT, "PyGILState_Ensure")) return self;
    return NULL;
#endif
}

static libhandle load_library(const char *path) {
#ifdef _WIN32
    wchar_t *w = widen(path);
    HMODULE h = w ? LoadLibraryExW(w, NULL, LOAD_WITH_ALTERED_SEARCH_PATH) : NULL;
    free(w);
    return h;
#else
    return dlopen(path, RTLD_NOW | RTLD_GLOBAL);
#endif
}

static const char *const FALLBACK_FORMATS[] = {
#ifdef _WIN32
    "python3%d.dll",
#elif defined(__APPLE__)
    "libpython3.%d.dylib",
    "/Library/Frameworks/Python.framework/Versions/3.%d/Python",
    "/opt/homebrew/opt/python@3.%d/Frameworks/Python.framework/Versions/3.%d/Python",
    "/usr/local/opt/python@3.%d/Frameworks/Python.framework/Versions/3.%d/Python",
#else
    "libpython3.%d.so.1.0",
    "libpython3.%d.so",
#endif
    NULL};

static void set_home(const char *home) {
    if (!home || !*home) return;
    if (py.SetPythonHome) {
#ifdef _WIN32
        wchar_t *w = widen(home);
#else
        wchar_t *w = py.DecodeLocale ? py.DecodeLocale(home, NULL) : NULL;
#endif
        if (w) py.SetPythonHome(w);   /* kept: Python reads it during and after initialisation */
    } else {
#ifdef _WIN32
        wchar_t *w = widen(home);
        if (w && !_wgetenv(L"PYTHONHOME")) _wputenv_s(L"PYTHONHOME", w);
        free(w);
#else
        setenv("PYTHONHOME", home, 0);   /* a Python without Py_SetPythonHome reads the variable */
#endif
    }
}

/* The text of a Python object (str()), malloc'd. Surrogate-escaped bytes (paths under a C locale) go
 * back to the bytes they stand for. */
static char *text_of(PyObject *o) {
    if (!o) return dup_str("");
    PyObject *s = py.Str(o), *b = NULL;
    char *u = NULL;
    Py_ssize_t n = 0;
    if (s) b = py.UnicodeAsEncodedString(s, "utf-8", "surrogateescape");
    if (!b) { py.ErrClear(); if (s) b = py.UnicodeAsEncodedString(s, "utf-8", "replace"); }
    if (b && py.BytesAsStringAndSize(b, &u, &n) < 0) u = NULL;
    char *out = dup_str(u ? u : "?");
    if (!u) py.ErrClear();
    if (b) py.DecRef(b);
    if (s) py.DecRef(s);
    return out;
}

/* "Type: message" of the pending Python exception (malloc'd), which is cleared; NULL if none. */
static char *exception_text(void) {
    PyObject *t = NULL, *v = NULL, *tb = NULL;
    py.ErrFetch(&t, &v, &tb);
    if (!t) return NULL;
    py.ErrNormalize(&t, &v, &tb);
    PyObject *tn = py.GetAttrString(t, "__name__");
    if (!tn) py.ErrClear();
    char *name = text_of(tn), *msg = text_of(v);
    size_t n = strlen(name) + strlen(msg) + 3;
    char *out = (char *)malloc(n);
    if (out) snprintf(out, n, "%s: %s", name, msg);
    free(name); free(msg);
    if (tn) py.DecRef(tn);
    py.DecRef(t);
    if (v) py.DecRef(v);
    if (tb) py.DecRef(tb);
    return out;
}

/* A path for Python: bytes on POSIX (decoded there with os.fsdecode, so that any locale, C/POSIX
 * included, gives back the same file), str from UTF-8 on Windows. NULL -> None. New reference. */
static PyObject *path_object(const char *p) {
    if (!p) { py.IncRef(py.None); return py.None; }
#ifdef _WIN32
    return py.UnicodeDecodeUTF8(p, (Py_ssize_t)strlen(p), "surrogateescape");
#else
    return py.BytesFromStringAndSize(p, (Py_ssize_t)strlen(p));
#endif
}

/* ------------------------------------------------------------------ which Python, and telling it
 * The order: RAILFMU_PYTHON (a library, or a JSON file with libpython, home and site), else the
 * Python recorded in resources/railfmu_native.json, else a search of the usual library
 * names (the recorded version first). A Python's site directories are used only with that Python:
 * the record's only when the interpreter has the record's version and ABI, a RAILFMU_PYTHON JSON's
 * 'site' list with its libpython, otherwise the interpreter's own site-packages. */
enum { SRC_HOST, SRC_OVERRIDE_JSON, SRC_OVERRIDE_LIB, SRC_RECORDED, SRC_SEARCH };
static const char *const SOURCE_NAMES[] = {"host", "override-json", "override-lib", "recorded", "search"};

static char py_choice[4000] = "";   /* the interpreter, its site directories: said at every fmi2Instantiate */
static int py_choice_warn = 0;      /* 1: not the recorded Python, or its site directories are not usable */

/* Run in the interpreter once, with the GIL held: applies the site rule above and describes the
 * choice. Returns (text as bytes, warn, error as bytes); paths come in as bytes (POSIX) or str. */
static const char BOOT_SOURCE[] =
    "def boot(source, config, lib, override, missing):\n"
    "    import json, os, site, sys, sysconfig\n"
    "    posix = os.name != 'nt'\n"
    "    def arg(p):\n"
    "        return os.fsdecode(p) if isinstance(p, bytes) else (p or '')\n"
    "    def jpath(s):\n"
    "        return os.fsdecode(s.encode('utf-8', 'surrogateescape')) if posix else s\n"
    "    def out(text, warn, err=''):\n"
    "        enc = lambda t: t.encode('utf-8', 'surrogateescape') if posix else t.encode('utf-8', 'replace')\n"
    "        try:\n"
    "            return enc(text), warn, enc(err)\n"
    "        except UnicodeEncodeError:\n"
    "            return text.encode('utf-8', 'replace'), warn, err.encode('utf-8', 'replace')\n"
    "    me = '%d.%d' % sys.version_info[:2]\n"
    "    abi = sysconfig.get_config_var('SOABI') or sys.implementation.cache_tag\n"
    "    rec = {}\n"
    "    cfg = arg(config)\n"
    "    if cfg and os.path.isfile(cfg):\n"
    "        try:\n"
    "            with open(cfg, encoding='utf-8') as f:\n"
    "                rec = json.load(f).get('python') or {}\n"
    "        except (OSError, ValueError, AttributeError):\n"
    "            rec = {}\n"
    "    rec_lib, rec_ver = rec.get('libpython') or '', rec.get('version') or '?'\n"
    "    rec_name = '%s (%s)' % (rec_lib or 'none recorded', rec_ver)\n"
    "    same = rec_ver == me and rec.get('soabi', abi) == abi\n"
    "    libname = arg(lib)\n"
    "    here = 'Python %s from %s' % (sys.version.split()[0], libname or sys.executable)\n"
    "    if source == 'host':\n"
    "        return out(\"the host process's \" + here, 0)\n"
    "    notes, warn, sites, origin = [], 0, [], ''\n"
    "    if source == 'override-json':\n"
    "        path = arg(override)\n"
    "        try:\n"
    "            with open(path, encoding='utf-8') as f:\n"
    "                d = json.load(f)\n"
    "        except (OSError, ValueError) as e:\n"
    "            return out('', 0, 'RAILFMU_PYTHON = %s cannot be read as JSON: %s' % (path, e))\n"
    "        if isinstance(d, dict) and isinstance(d.get('python'), dict):\n"
    "            d = d['python']\n"
    "        known = ('libpython', 'home', 'site', 'version', 'platform', 'executable', 'soabi', 'packages')\n"
    "        bad = sorted(set(d) - set(known)) if isinstance(d, dict) else ['(the file is not a JSON object)']\n"
    "        if bad:\n"
    "            return out('', 0, 'RAILFMU_PYTHON = %s: unknown key(s) %s; the keys are %s' % (path, ', '.join(bad), ', '.join(known)))\n"
    "        if 'site' in d:\n"
    "            if not isinstance(d['site'], list) or not all(isinstance(x, str) for x in d['site']):\n"
    "                return out('', 0, \"RAILFMU_PYTHON = %s: 'site' must be a list of directory paths\" % path)\n"
    "            sites, origin = [jpath(x) for x in d['site']], \"RAILFMU_PYTHON's site list\"\n"
    "        what = 'RAILFMU_PYTHON = ' + path\n"
    "    elif source == 'override-lib':\n"
    "        what = 'RAILFMU_PYTHON = ' + arg(override)\n"
    "    elif source == 'recorded':\n"
    "        what = 'the Python recorded in the FMU'\n"
    "        if same:\n"
    "            sites, origin = [jpath(x) for x in rec.get('site', [])], 'recorded in the FMU'\n"
    "        else:\n"
    "            warn = 1\n"
    "            notes.append('its version or ABI (%s, %s) is not the recorded one (%s, %s): the recorded site '\n"
    "                         'directories are not used' % (me, abi, rec_ver, rec.get('soabi', '?')))\n"
    "    else:\n"
    "        what, warn = 'found by search', 1\n"
    "        notes.append('not the Python recorded in the FMU: %s %s' % (rec_name, arg(missing)))\n"
    "        if same and rec.get('site'):\n"
    "            sites, origin = [jpath(x) for x in rec['site']], 'recorded in the FMU; same version and ABI'\n"
    "    if source.startswith('override'):\n"
    "        real = lambda p: os.path.realpath(p) if p else ''\n"
    "        if not rec_lib or real(libname) != real(jpath(rec_lib)):\n"
    "            warn = 1\n"
    "            notes.append('not the Python recorded in the FMU, ' + rec_name)\n"
    "    added, skipped = [], []\n"
    "    for d in sites:\n"
    "        if os.path.isdir(d):\n"
    "            if d not in sys.path:\n"
    "                site.addsitedir(d)\n"
    "            added.append(d)\n"
    "        else:\n"
    "            skipped.append(d)\n"
    "    if skipped:\n"
    "        warn = 1\n"
    "        notes.append('site directories that do not exist, skipped: ' + ', '.join(skipped))\n"
    "    if added:\n"
    "        where = 'site directories (%s): %s' % (origin, ', '.join(added))\n"
    "    else:\n"
    "        own = [p for p in site.getsitepackages() if os.path.isdir(p)]\n"
    "        where = 'its own site-packages: ' + (', '.join(own) or 'none')\n"
    "    if not getattr(sys, 'argv', None):\n"
    "        sys.argv = ['']\n"
    "    return out('%s, %s; %s' % (here, what, where) + ''.join('; ' + n for n in notes), warn)\n";

/* Run BOOT_SOURCE's boot() (GIL held); fills py_choice or py_problem. 1 on success. */
static int run_boot(int source, const char *config_path, const char *lib, const char *override, const char *missing) {
    PyObject *builtins = py.ImportModule("builtins"), *exec = NULL, *g = py.DictNew(), *r = NULL;
    if (builtins) exec = py.GetAttrString(builtins, "exec");
    if (exec && g) {
        PyObject *code = py.UnicodeDecodeUTF8(BOOT_SOURCE, (Py_ssize_t)strlen(BOOT_SOURCE), "strict");
        PyObject *args = py.TupleNew(2);
        py.IncRef(g);
        py.TupleSetItem(args, 0, code);
        py.TupleSetItem(args, 1, g);
        PyObject *done = py.Call(exec, args, NULL);
        py.DecRef(args);
        PyObject *boot = done ? py.DictGetItemString(g, "boot") : NULL;   /* borrowed */
        if (done) py.DecRef(done);
        if (boot) {
            PyObject *a = py.TupleNew(5);
            py.TupleSetItem(a, 0, py.UnicodeDecodeUTF8(SOURCE_NAMES[source], (Py_ssize_t)strlen(SOURCE_NAMES[source]), "strict"));
            py.TupleSetItem(a, 1, path_object(config_path));
            py.TupleSetItem(a, 2, path_object(lib));
            py.TupleSetItem(a, 3, path_object(override));
            py.TupleSetItem(a, 4, path_object(missing));
            r = py.Call(boot, a, NULL);
            py.DecRef(a);
        }
    }
    int ok = 0;
    if (r) {
        PyObject *text = py.SequenceGetItem(r, 0), *warn = py.SequenceGetItem(r, 1), *err = py.SequenceGetItem(r, 2);
        char *t = NULL, *e = NULL;
        Py_ssize_t n = 0;
        if (text && err && py.BytesAsStringAndSize(text, &t, &n) == 0 && py.BytesAsStringAndSize(err, &e, &n) == 0) {
            if (e && *e) {
                snprintf(py_problem, sizeof py_problem, "%s", e);
            } else {
                snprintf(py_choice, sizeof py_choice, "%s", t);
                py_choice_warn = warn && py.IsTrue(warn) > 0;
                ok = 1;
            }
        }
        if (text) py.DecRef(text);
        if (warn) py.DecRef(warn);
        if (err) py.DecRef(err);
        py.DecRef(r);
    }
    if (!ok && !py_problem[0]) {
        char *why = exception_text();
        snprintf(py_problem, sizeof py_problem, "the native layer's start-up code failed in Python: %s",
                 why ? why : "no exception");
        free(why);
    }
    py.ErrClear();
    if (exec) py.DecRef(exec);
    if (builtins) py.DecRef(builtins);
    if (g) py.DecRef(g);
    return ok;
}

static const char *load_error(void) {
#ifdef _WIN32
    static char buf[512];
    DWORD e = GetLastError();
    if (!FormatMessageA(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL, e, 0, buf, sizeof buf, NULL))
        snprintf(buf, sizeof buf, "error %lu", (unsigned long)e);
    return buf;
#else
    const char *e = dlerror();
    return e ? e : "unknown error";
#endif
}

/* The file a loaded Python library was loaded from (malloc'd; fallback if it cannot be told). */
static char *library_file(libhandle h, const char *fallback) {
#ifdef _WIN32
    wchar_t w[32768];
    DWORD n = GetModuleFileNameW(h, w, 32768);
    int k = n ? WideCharToMultiByte(CP_UTF8, 0, w, -1, NULL, 0, NULL, NULL) : 0;
    char *s = k > 0 ? (char *)malloc((size_t)k) : NULL;
    if (!s) return dup_str(fallback);
    WideCharToMultiByte(CP_UTF8, 0, w, -1, s, k, NULL, NULL);
    return s;
#else
    Dl_info info;
    void *f = dlsym(h, "Py_IsInitialized");
    if (f && dladdr(f, &info) && info.dli_fname && *info.dli_fname) {
        char *real = realpath(info.dli_fname, NULL);   /* /lib -> /usr/lib: where its prefix is */
        return real ? real : dup_str(info.dli_fname);
    }
    return dup_str(fallback);
#endif
}

static int is_file(const char *path) {
    FILE *f = open_utf8(path);
    if (f) fclose(f);
    return f != NULL;
}

/* Does home hold the standard library of Python 3.minor? */
static int has_stdlib(const char *home, int minor) {
    char p[4096];
#ifdef _WIN32
    (void)minor;
    snprintf(p, sizeof p, "%s/Lib/encodings/__init__.py", home);
#else
    snprintf(p, sizeof p, "%s/lib/python3.%d/encodings/__init__.py", home, minor);
#endif
    return is_file(p);
}

/* The prefix of the library file's own Python: its folder or one of the three above that holds the
 * standard library (PREFIX/lib/libpython3.X.so, PREFIX/lib/<multiarch>/..., PREFIX/python3X.dll,
 * .../Python.framework/Versions/3.X/Python). malloc'd, or NULL. */
static char *stdlib_home(const char *lib, int minor) {
    char *d = dup_str(lib);
    for (int up = 0; d && up < 4; up++) {
        char *cut = strrchr(d, '/');
#ifdef _WIN32
        char *bs = strrchr(d, '\\');
        if (bs && (!cut || bs > cut)) cut = bs;
#endif
        if (!cut || cut == d) break;
        *cut = 0;
        if (has_stdlib(d, minor)) return d;
    }
    free(d);
    return NULL;
}

/* The minor version of the loaded library (py_lib), from Py_GetVersion; -1 if it is not Python 3. */
static int python_minor(char *version, size_t n) {
    const char *(*get)(void) = NULL;
    *(void **)&get = sym("Py_GetVersion");
    const char *v = get ? get() : NULL;
    int major = 0, minor = -1;
    snprintf(version, n, "%s", v ? v : "unknown");
    char *sp = strchr(version, ' ');
    if (sp) *sp = 0;
    if (!v || sscanf(v, "%d.%d", &major, &minor) != 2 || major != 3) return -1;
    return minor;
}

/* Load the library at path (RTLD_GLOBAL); on failure append why to tried. */
static libhandle try_load(const char *path, char *tried, size_t n) {
    libhandle h = load_library(path);
    if (!h) {
        size_t k = strlen(tried);
        snprintf(tried + k, n - k, "%s%s (%s)", k ? "; " : "", path, load_error());
    }
    return h;
}

/* Make a usable interpreter: the host's, or one this library loads and starts (once per process). */
static int ensure_python(const char *config_path, const char *config_text) {
    lock();
    if (py_ready) { unlock(); return 1; }
    if (py_problem[0]) { unlock(); return 0; }
    char *lib_path = NULL, *home = NULL, *platform = NULL, *override_text = NULL, *file = NULL, *rec = NULL;
    const char *override = getenv("RAILFMU_PYTHON");
    char tried[2000] = "", missing[2000] = "", version[64] = "";
    int source = SRC_SEARCH, minor = -1;
    libhandle h = python_in_process();
    if (h) {
#ifndef _WIN32
        py_lib = NULL;   /* resolve through the process's global scope */
#else
        py_lib = h;
#endif
        if (!resolve_api()) goto done;
        if (py.IsInitialized()) {
            int gil = py.GILEnsure();
            py_ready = run_boot(SRC_HOST, config_path, NULL, NULL, NULL);
            py.GILRelease(gil);
            goto done;
        }
    }
    if (override && *override) {
        size_t n = strlen(override);
        if (n > 5 && strcmp(override + n - 5, ".json") == 0) {
            source = SRC_OVERRIDE_JSON;
            override_text = read_file(override);
            if (!override_text) {
                snprintf(py_problem, sizeof py_problem, "RAILFMU_PYTHON names %s, which cannot be read", override);
                goto done;
            }
            lib_path = json_string(override_text, "libpython");
            home = json_string(override_text, "home");
            if (!lib_path || !*lib_path) {
                snprintf(py_problem, sizeof py_problem, "RAILFMU_PYTHON = %s has no \"libpython\": give the path of "
                         "the Python's shared library there (see 'railfmu fmu-python')", override);
                goto done;
            }
        } else {
            source = SRC_OVERRIDE_LIB;
            lib_path = dup_str(override);
        }
        h = try_load(lib_path, tried, sizeof tried);
        if (!h) {
            snprintf(py_problem, sizeof py_problem,
                     "RAILFMU_PYTHON = %s: cannot load the Python library: %s; set RAILFMU_PYTHON to the shared "
                     "library of a Python 3 that has numpy and scipy (e.g. libpython3.11.so.1.0, python311.dll), or "
                     "a JSON file naming it, or unset it", override, tried);
            goto done;
        }
    } else {
        platform = json_string(config_text, "platform");
        if (platform && strcmp(platform, PLATFORM) == 0) rec = json_string(config_text, "libpython");
        if (rec && *rec) {
            h = try_load(rec, tried, sizeof tried);
            if (h) {
                source = SRC_RECORDED;
                lib_path = rec;
                rec = NULL;
                home = json_string(config_text, "home");
            } else {
                snprintf(missing, sizeof missing, "cannot be loaded: %s", tried);
            }
        } else if (platform && strcmp(platform, PLATFORM) != 0) {
            snprintf(missing, sizeof missing, "is one for %s, not %s", platform, PLATFORM);
        } else {
            snprintf(missing, sizeof missing, "is not in %s", config_path ? config_path : "the FMU");
        }
        if (!h) {
            /* the recorded version first: its site directories are usable with the same version and ABI */
            char *rv = json_string(config_text, "version");
            int first = -1;
            if (!rv || sscanf(rv, "3.%d", &first) != 1) first = -1;
            free(rv);
            for (int pass = 0; !h && pass < 8; pass++) {
                int v = pass == 0 ? first : 15 - pass;   /* 14 ... 8 */
                if (v < 0 || (pass > 0 && v == first)) continue;
                for (int k = 0; !h && FALLBACK_FORMATS[k]; k++) {
                    char name[512];
                    snprintf(name, sizeof name, FALLBACK_FORMATS[k], v, v);
                    h = load_library(name);
                    if (h) lib_path = dup_str(name);
                }
            }
        }
        if (!h) {
            snprintf(py_problem, sizeof py_problem,
                     "no Python library found: the one recorded in the FMU %s, and none of the usual names of "
                     "libpython 3.8-3.14 is on the library search path. Install Python 3 with numpy and scipy, or "
                     "set RAILFMU_PYTHON to its shared library (e.g. /usr/lib/x86_64-linux-gnu/libpython3.11.so.1.0, "
                     "python311.dll); 'railfmu fmu-python FMU --python PATH' records one in a copy of the FMU",
                     missing);
            goto done;
        }
    }
    py_lib = h;
    file = library_file(h, lib_path);
    minor = python_minor(version, sizeof version);
    if (minor < 8) {
        snprintf(py_problem, sizeof py_problem, "%s is Python %s: the FMUs need Python 3.8 or later (with numpy and "
                 "scipy); set RAILFMU_PYTHON to another one", file, version);
        goto done;
    }
    if (!resolve_api()) goto done;
    if (!py.IsInitialized()) {
        /* the prefix of its standard library: the one given if it holds it, else the library's own */
        if (home && *home && !has_stdlib(home, minor)) {
            if (source == SRC_OVERRIDE_JSON) {
                snprintf(py_problem, sizeof py_problem, "RAILFMU_PYTHON = %s: its \"home\" %s holds no standard "
                         "library of Python %s (lib/python3.%d/); give that Python's sys.base_prefix",
                         override, home, version, minor);
                goto done;
            }
            free(home);
            home = NULL;
        }
        if (!home || !*home) { free(home); home = stdlib_home(file, minor); }
#ifndef _WIN32
        if (!home) {   /* starting it would abort the process (Python's fatal error): refuse instead */
            snprintf(py_problem, sizeof py_problem, "cannot find the standard library of Python %s loaded from %s "
                     "(lib/python3.%d/ in the library's folder or the three above); set RAILFMU_PYTHON to a JSON "
                     "file with its \"libpython\" and \"home\" (sys.base_prefix)", version, file, minor);
            goto done;
        }
#endif
        set_home(home);
        py.InitializeEx(0);   /* 0: leave the host's signal handlers alone */
        if (!py.IsInitialized()) {
            snprintf(py_problem, sizeof py_problem, "Python %s (%s) did not initialise", version, file);
            goto done;
        }
        int ok = run_boot(source, config_path, file, override, missing);
        py.EvalSaveThread();   /* release the GIL: every call takes it with PyGILState_Ensure */
        if (!ok) goto done;
    }
    py_ready = 1;
done:
    free(lib_path); free(home); free(platform); free(override_text); free(file); free(rec);
    unlock();
    return py_ready;
}

/* ------------------------------------------------------------------ the instance */
/* The slave's methods on the hot path, looked up once per slave object. */
enum { M_DO_STEP, M_GET_REAL, M_SET_REAL, M_GET_INTEGER, M_SET_INTEGER, M_GET_BOOLEAN, M_SET_BOOLEAN, M_COUNT };
static const char *const METHOD_NAMES[M_COUNT] = {"do_step", "get_real", "set_real", "get_integer", "set_integer",
                                                  "get_boolean", "set_boolean"};

typedef struct {
    PyObject *slave, *cls;
    PyObject *methods[M_COUNT];   /* bound methods of slave (NULL: look up at each call) */
    PyObject *log_queue;          /* slave.log_queue, the list pythonfmu's Fmi2Slave.log appends to */
    char *name, *resources, *guid;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    int logging_on, visible;
    char **strings;     /* fmi2GetString results, valid until the next call */
    size_t nstrings;
    PyObject *values;           /* the slave's value buffer (a numpy array, referenced), or NULL */
    double *buf;                /* its data */
    int *get_slot, *set_slot;   /* per value reference: the slot fmi2GetReal reads / fmi2SetReal writes, -1 */
    size_t nslots;              /* value references in the maps */
    size_t nbuf, flag_offset;   /* doubles in buf; a set input's flag is at slot + flag_offset */
    /* the native step (slave.native_step()), run by fmi2DoStep while step_ok */
    PyObject *step_ref;         /* what native_step returned (keeps its arrays alive), or NULL */
    int (*step_fn)(double *, double *, int64_t *, double *, void *, double, double);
    double *step_xs, *step_data;
    int64_t *step_meta;
    void *step_prm;
    size_t t_slot;              /* buf[t_slot]: the FMU's time */
    double time_tol;            /* |t - t_FMU| <= time_tol*max(1 s, |t_FMU|) is the FMU's time */
    int step_ok;                /* 1: no call has reached the slave's methods since the step was asked for */
    int step_warned;            /* 1: a failure of native_step was reported once */
    int state;                  /* ST_*: where the FMI 2.0 state machine is */
    char last_error[1024];      /* the last error message, for the reason of the error state */
    char error_reason[1200];    /* why the instance is in the error state */
} Instance;

typedef struct {
    PyObject *state;    /* what _get_fmu_state returned */
    PyObject *bytes;    /* its serialisation, made on demand */
} State;

static void emit(Instance *c, fmi2Status status, const char *category, const char *msg) {
    if (!c) return;
    if (status >= fmi2Error) snprintf(c->last_error, sizeof c->last_error, "%s", msg);
    if (!c->logger) return;
    if (status < fmi2Warning && !c->logging_on) return;
    /* the message is the format string of a printf-style logger: double every '%' */
    size_t n = strlen(msg), k = 0;
    for (size_t i = 0; i < n; i++) k += msg[i] == '%';
    char *esc = (char *)malloc(n + k + 1);
    if (!esc) return;
    char *o = esc;
    for (size_t i = 0; i < n; i++) { *o++ = msg[i]; if (msg[i] == '%') *o++ = '%'; }
    *o = 0;
    c->logger(c->env, c->name, status, category ? category : "logAll", esc);
    free(esc);
}

static void emitf(Instance *c, fmi2Status status, const char *fmt, ...) {
    char buf[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    emit(c, status, status >= fmi2Error ? "logStatusError" : (status == fmi2Warning ? "logStatusWarning" : "logAll"), buf);
}

/* Report the pending Python exception to the logger as an error; clear it. */
static void report_exception(Instance *c, const char *fn) {
    char *why = exception_text();
    if (!why) return;
    emitf(c, fmi2Error, "%s: %s", fn, why);
    free(why);
}

/* Send the slave's queued messages to the logger and empty the queue. */
static void flush_log(Instance *c) {
    if (!c->slave) return;
    PyObject *q = c->log_queue;
    if (q) py.IncRef(q);
    else q = py.GetAttrString(c->slave, "log_queue");
    if (!q) { py.ErrClear(); return; }
    Py_ssize_t n = py.ListSize(q);
    if (n == 0) { py.DecRef(q); return; }
    if (n < 0) { py.ErrClear(); py.DecRef(q); return; }
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *m = py.ListGetItem(q, i);   /* borrowed */
        if (!m) { py.ErrClear(); continue; }
        PyObject *st = py.GetAttrString(m, "status"), *cat = py.GetAttrString(m, "category"),
                 *msg = py.GetAttrString(m, "msg");
        long s = st ? py.LongAsLong(st) : fmi2Error;
        if (py.ErrOccurred()) { py.ErrClear(); s = fmi2Error; }
        if (s < fmi2OK) s = fmi2OK;
        if (s > fmi2Fatal) s = fmi2Fatal;
        char *ctext = cat && cat != py.None ? text_of(cat) : NULL, *mtext = text_of(msg);
        emit(c, (fmi2Status)s, ctext, mtext);
        free(ctext); free(mtext);
        if (st) py.DecRef(st);
        if (cat) py.DecRef(cat);
        if (msg) py.DecRef(msg);
        py.ErrClear();
    }
    py.ListSetSlice(q, 0, n, NULL);
    py.ErrClear();
    py.DecRef(q);
}

/* slave.<name>(*args); args (a tuple or NULL) is consumed. A new reference or NULL with an exception set. */
static PyObject *call(Instance *c, const char *name, PyObject *args) {
    PyObject *m = NULL;
    for (int k = 0; k < M_COUNT; k++)
        if (c->methods[k] && strcmp(METHOD_NAMES[k], name) == 0) { m = c->methods[k]; py.IncRef(m); break; }
    if (!m) m = py.GetAttrString(c->slave, name);
    if (!m) { if (args) py.DecRef(args); return NULL; }
    if (!args) args = py.TupleNew(0);
    PyObject *r = args ? py.Call(m, args, NULL) : NULL;
    py.DecRef(m);
    if (args) py.DecRef(args);
    return r;
}

static PyObject *tuple(int n, ...) {
    va_list ap;
    PyObject *t = py.TupleNew(n);
    va_start(ap, n);
    for (int i = 0; i < n; i++) {
        PyObject *o = va_arg(ap, PyObject *);
        if (!o) { o = py.None; py.IncRef(o); }
        py.TupleSetItem(t, i, o);   /* steals */
    }
    va_end(ap);
    return t;
}

/* The FMI status of a method's result (consumed). */
static fmi2Status status_of(Instance *c, const char *fn, PyObject *r, int is_step) {
    fmi2Status st = fmi2OK;
    if (!r) {
        report_exception(c, fn);
        st = fmi2Error;
    } else {
        if (r == py.None || r == py.True) st = fmi2OK;
        else if (r == py.False) st = is_step ? fmi2Discard : fmi2Error;
        else {
            long v = py.LongAsLong(r);
            if (py.ErrOccurred()) {            /* not a status: say so, never report OK */
                report_exception(c, fn);
                st = fmi2Error;
            } else {
                st = v <= fmi2OK ? fmi2OK : (v >= fmi2Error ? fmi2Error : (fmi2Status)v);
            }
        }
        py.DecRef(r);
    }
    flush_log(c);
    return st;
}

/* ------------------------------------------------------------------ the FMI 2.0 co-simulation state machine
 * Which call is allowed in which state (FMI 2.0, section 4.2.4, the table of the co-simulation state
 * machine); a call in another state is answered with fmi2Error and a message naming the call and the
 * state, and changes nothing. This FMU steps synchronously and undoes a discarded step itself (it stays at
 * the start of the step), so of the standard's states it has instantiated, initializationMode,
 * stepComplete, terminated and error (stepInProgress, stepFailed and stepCanceled never arise). An
 * fmi2Error that refused a call or an argument and changed nothing leaves the state as it was; a failed
 * fmi2ExitInitializationMode leaves the instance in the error state: fmi2Reset, fmi2FreeInstance,
 * fmi2SetDebugLogging, the getters (values for diagnosis only, with fmi2Warning) and the FMU-state
 * functions, to restore a state saved before, are what is left. Kept apart from the calls into Python so
 * that a compiled fast path can use the same checks. */
enum { ST_INSTANTIATED = 1, ST_INIT_MODE = 2, ST_STEP_COMPLETE = 4, ST_TERMINATED = 8, ST_ERROR = 16 };
#define ST_ANY (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)
#define ST_GET (ST_INIT_MODE | ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)
#define ST_SET (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP_COMPLETE)
static const char *const ST_NAMES[] = {"instantiated", "initializationMode", "stepComplete", "terminated", "error"};

static const char *state_name(int st) {
    for (int k = 0; k < 5; k++)
        if (st == 1 << k) return ST_NAMES[k];
    return "unknown";
}

/* What to do instead, for the common mistakes. */
static const char *state_hint(int st, const char *fn) {
    if (strcmp(fn, "fmi2DoStep") == 0 && (st == ST_INSTANTIATED || st == ST_INIT_MODE))
        return "; initialise the FMU first (fmi2EnterInitializationMode, start values, fmi2ExitInitializationMode)";
    if (st == ST_TERMINATED) return "; the instance was terminated: fmi2Reset to run it again, or fmi2FreeInstance";
    if (st == ST_STEP_COMPLETE && strncmp(fn, "fmi2Set", 7) != 0)
        return "; the instance is already initialised: fmi2Reset to start again";
    return "";
}

/* 1 if fn may be called in c's state, else 0 after an fmi2Error message naming the call and the state. */
static int allowed(Instance *c, const char *fn, int mask) {
    if (c->state & mask) return 1;
    char can[200] = "";
    for (int k = 0; k < 5; k++)
        if (mask & (1 << k)) {
            size_t n = strlen(can);
            snprintf(can + n, sizeof can - n, "%s%s", n ? ", " : "", ST_NAMES[k]);
        }
    if (c->state == ST_ERROR)
        emitf(c, fmi2Error, "%s is not allowed in state error (%s): only fmi2Reset, fmi2FreeInstance, "
              "fmi2SetDebugLogging, the getters (for diagnosis) and the FMU-state functions are; %s is allowed in "
              "%s (FMI 2.0 co-simulation state machine)", fn, c->error_reason, fn, can[0] ? can : "no state");
    else
        emitf(c, fmi2Error, "%s is not allowed in state %s; it is allowed in %s (FMI 2.0 co-simulation state "
              "machine)%s", fn, state_name(c->state), can[0] ? can : "no state", state_hint(c->state, fn));
    return 0;
}

/* The state after a call: OK or Warning move it to next, an error keeps it (see above). */
static fmi2Status advance(Instance *c, fmi2Status st, int next) {
    if (st <= fmi2Warning) c->state = next;
    return st;
}

/* The state a restored FMU state put the slave in (its fmi_mode), GIL held. */
static int slave_state(Instance *c) {
    static const char *const MODES[] = {"INSTANTIATED", "INIT", "STEP", "TERMINATED"};
    PyObject *m = py.GetAttrString(c->slave, "fmi_mode");
    char *t = m ? text_of(m) : NULL;
    int st = ST_STEP_COMPLETE;
    for (int k = 0; t && k < 4; k++)
        if (strcmp(t, MODES[k]) == 0) st = 1 << k;
    if (!m) py.ErrClear();
    else py.DecRef(m);
    free(t);
    return st;
}

#define ENTER(fn, mask) \
    Instance *c = (Instance *)comp; \
    if (!c || !py_ready) return fmi2Error; \
    if (!allowed(c, fn, mask)) return fmi2Error; \
    c->step_ok = 0;   /* a call into the slave may change what its step needs: ask again after the next doStep */ \
    int gil = py.GILEnsure(); \
    const char *fname = fn; (void)fname;
#define LEAVE(st) do { fmi2Status st_ = (st); py.GILRelease(gil); return st_; } while (0)
/* A getter's status: in the error state the values are for diagnosis only, and the FMU says so. */
static fmi2Status got(Instance *c, const char *fn, fmi2Status st) {
    if (st == fmi2OK && c->state == ST_ERROR) {
        emitf(c, fmi2Warning, "%s: the instance is in the error state (%s): the values are for diagnosis only", fn,
              c->error_reason);
        return fmi2Warning;
    }
    return st;
}
/* value[] must be there when values are asked for or given */
#define NEED_VALUES() \
    if (nvr > 0 && !value) { \
        emitf(c, fmi2Error, "%s: value is NULL for %lu value references", fname, (unsigned long)nvr); \
        LEAVE(fmi2Error); \
    }

/* Forget the native step (GIL held). */
static void drop_step(Instance *c) {
    if (c->step_ref) py.DecRef(c->step_ref);
    c->step_ref = NULL;
    c->step_fn = NULL;
    c->step_xs = c->step_data = NULL;
    c->step_meta = NULL;
    c->step_prm = NULL;
    c->step_ok = 0;
}

static void drop_cache(Instance *c) {
    drop_step(c);
    for (int k = 0; k < M_COUNT; k++) {
        if (c->methods[k]) py.DecRef(c->methods[k]);
        c->methods[k] = NULL;
    }
    if (c->log_queue) py.DecRef(c->log_queue);
    c->log_queue = NULL;
    if (c->values) py.DecRef(c->values);
    c->values = NULL;
    c->buf = NULL;
    free(c->get_slot); free(c->set_slot);
    c->get_slot = c->set_slot = NULL;
    c->nslots = c->nbuf = c->flag_offset = 0;
}

/* A map of value references to slots (int32 per reference, from bytes), each checked against the buffer's
 * size n (a slot outside it, or whose flag would be, is -1: that reference takes the slave's methods). */
static int *slot_map(PyObject *b, size_t *count, size_t n, size_t flag_offset) {
    char *p = NULL;
    Py_ssize_t len = 0;
    if (!b || py.BytesAsStringAndSize(b, &p, &len) < 0 || len % 4) return NULL;
    size_t k = (size_t)len / 4;
    int *m = (int *)malloc((k ? k : 1) * sizeof(int));
    if (!m) return NULL;
    for (size_t i = 0; i < k; i++) {
        int v;
        memcpy(&v, p + 4 * i, 4);
        m[i] = v >= 0 && (size_t)v < n && (size_t)v + flag_offset < n ? v : -1;
    }
    *count = k;
    return m;
}

/* The slave's value buffer and maps (slave.native_layout()), GIL held; none if the slave has no layout. */
static void fill_layout(Instance *c) {
    PyObject *r = call(c, "native_layout", NULL);
    PyObject *arr = r ? py.SequenceGetItem(r, 0) : NULL, *g = r ? py.SequenceGetItem(r, 1) : NULL,
             *s = r ? py.SequenceGetItem(r, 2) : NULL, *f = r ? py.SequenceGetItem(r, 3) : NULL;
    PyObject *data = arr ? py.GetAttrString(arr, "ctypes") : NULL, *addr = data ? py.GetAttrString(data, "data") : NULL,
             *size = arr ? py.GetAttrString(arr, "size") : NULL;
    void *ptr = addr ? py.LongAsVoidPtr(addr) : NULL;
    long n = size ? py.LongAsLong(size) : -1, off = f ? py.LongAsLong(f) : -1;
    if (!py.ErrOccurred() && ptr && n >= 0 && off >= 0) {
        size_t ng = 0, ns = 0;
        c->get_slot = slot_map(g, &ng, (size_t)n, 0);
        c->set_slot = slot_map(s, &ns, (size_t)n, (size_t)off);
        if (c->get_slot && c->set_slot && ng == ns) {
            c->values = arr;
            py.IncRef(arr);
            c->buf = (double *)ptr;
            c->nslots = ng;
            c->nbuf = (size_t)n;
            c->flag_offset = (size_t)off;
        } else {
            free(c->get_slot); free(c->set_slot);
            c->get_slot = c->set_slot = NULL;
        }
    }
    py.ErrClear();
    PyObject *refs[] = {r, arr, g, s, f, data, addr, size};
    for (size_t i = 0; i < sizeof refs / sizeof refs[0]; i++)
        if (refs[i]) py.DecRef(refs[i]);
}

/* Ask the slave for its native step (GIL held, after a doStep it ran): step_ok when it has one. */
static void refresh_step(Instance *c) {
    drop_step(c);
    if (!c->buf) return;
    PyObject *r = call(c, "native_step", NULL);
    if (!r) {
        if (!c->step_warned) {
            c->step_warned = 1;
            char *e = exception_text();
            emitf(c, fmi2Warning, "the compiled doStep is not available, every doStep runs in Python: %s", e);
            free(e);
        }
        py.ErrClear();
        return;
    }
    if (r == py.None) { py.DecRef(r); return; }
    PyObject *it[7] = {NULL};
    int ok = py.SequenceSize(r) == 8;
    for (int i = 0; ok && i < 7; i++) ok = (it[i] = py.SequenceGetItem(r, i)) != NULL;
    if (ok) {
        void *fn = py.LongAsVoidPtr(it[0]), *xs = py.LongAsVoidPtr(it[1]), *meta = py.LongAsVoidPtr(it[2]),
             *data = py.LongAsVoidPtr(it[3]), *prm = py.LongAsVoidPtr(it[4]);
        long slot = py.LongAsLong(it[5]);
        double tol = py.FloatAsDouble(it[6]);
        ok = !py.ErrOccurred() && fn && xs && meta && data && prm && slot >= 0 && (size_t)slot < c->nbuf &&
             tol >= 0.0 && ((int64_t *)meta)[1] == (int64_t)c->nbuf;
        if (ok) {
            memcpy(&c->step_fn, &fn, sizeof fn);   /* a data pointer to a function pointer, as dlsym's are */
            c->step_xs = (double *)xs;
            c->step_meta = (int64_t *)meta;
            c->step_data = (double *)data;
            c->step_prm = prm;
            c->t_slot = (size_t)slot;
            c->time_tol = tol;
            c->step_ref = r;
            c->step_ok = 1;
            r = NULL;
        }
    }
    for (int i = 0; i < 7; i++)
        if (it[i]) py.DecRef(it[i]);
    if (r) py.DecRef(r);
    py.ErrClear();
}

/* fmi2DoStep by the native step, with no Python: 1 if done, 0 if the slave's do_step must take it (the checks
 * of its _do_step; the function writes nothing when it declines). */
static int native_step(Instance *c, double t, double h) {
    if (!c->step_ok || c->state != ST_STEP_COMPLETE) return 0;
    double *b = c->buf, tf = b[c->t_slot];
    double scale = tf > 1.0 ? tf : (tf < -1.0 ? -tf : 1.0), d = t - tf;
    if (!(h > 0.0 && h <= DBL_MAX) || !((d < 0.0 ? -d : d) <= c->time_tol * scale)) return 0;
    size_t nu = (size_t)c->step_meta[4];
    for (size_t i = 0; i < nu; i++)
        if (!(b[i] <= DBL_MAX && b[i] >= -DBL_MAX)) return 0;
    if (c->step_fn(b, c->step_xs, c->step_meta, c->step_data, c->step_prm, t, h) != 0) return 0;
    b[c->t_slot] = t + h;
    return 1;
}

static void fill_cache(Instance *c) {
    drop_cache(c);
    for (int k = 0; k < M_COUNT; k++) {
        c->methods[k] = py.GetAttrString(c->slave, METHOD_NAMES[k]);
        if (!c->methods[k]) py.ErrClear();
    }
    c->log_queue = py.GetAttrString(c->slave, "log_queue");
    if (!c->log_queue) py.ErrClear();
    fill_layout(c);
}

static PyObject *make_slave(Instance *c) {
    PyObject *kw = py.DictNew();
    PyObject *n = py.UnicodeDecodeUTF8(c->name, (Py_ssize_t)strlen(c->name), "replace");
#ifdef _WIN32
    PyObject *r = py.UnicodeDecodeUTF8(c->resources, (Py_ssize_t)strlen(c->resources), "surrogateescape");
#else
    PyObject *r = py.UnicodeDecodeFSDefault(c->resources);
#endif
    PyObject *v = py.BoolFromLong(c->visible);
    PyObject *out = NULL;
    if (kw && n && r && v) {
        py.DictSetItemString(kw, "instance_name", n);
        py.DictSetItemString(kw, "resources", r);
        py.DictSetItemString(kw, "visible", v);
        PyObject *args = py.TupleNew(0);
        out = py.Call(c->cls, args, kw);
        py.DecRef(args);
    }
    if (kw) py.DecRef(kw);
    if (n) py.DecRef(n);
    if (r) py.DecRef(r);
    if (v) py.DecRef(v);
    return out;
}

static void free_strings(Instance *c) {
    for (size_t i = 0; i < c->nstrings; i++) free(c->strings[i]);
    free(c->strings);
    c->strings = NULL;
    c->nstrings = 0;
}

static void free_instance(Instance *c) {
    free_strings(c);
    free(c->name); free(c->resources); free(c->guid);
    free(c);
}

static int kernel_hint_given = 0;   /* the pure-Python hint is given once per process */

/* The message of every instantiation (GIL held): the Python in use, its site directories and how the
 * kernels run; a warning when it is not the recorded Python or the kernels cannot be compiled, else
 * an info message (shown with logging on). */
static void announce(Instance *c) {
    PyObject *r = call(c, "runtime_report", NULL);
    PyObject *text = r ? py.SequenceGetItem(r, 0) : NULL, *fault = r ? py.SequenceGetItem(r, 1) : NULL;
    char *k = text ? text_of(text) : dup_str("not reported by this slave");
    int kwarn = fault && py.IsTrue(fault) > 0;
    py.ErrClear();
    if (text) py.DecRef(text);
    if (fault) py.DecRef(fault);
    if (r) py.DecRef(r);
    const char *hint = "";
    if (kwarn) {
        lock();
        if (!kernel_hint_given) {
            kernel_hint_given = 1;
            hint = ". To run the compiled kernels, install numba in that Python (python -m pip install numba) or set "
                   "RAILFMU_PYTHON to a Python that has numpy, scipy and numba; 'railfmu doctor FMU' shows what an FMU "
                   "finds on this machine (said once per process)";
        }
        unlock();
    }
    emitf(c, py_choice_warn || kwarn ? fmi2Warning : fmi2OK, "fmi2Instantiate: %s; kernels: %s%s", py_choice, k, hint);
    free(k);
}

/* ------------------------------------------------------------------ FMI 2.0: common functions */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    (void)nCategories; (void)categories;
    Instance *c = (Instance *)comp;
    if (!c) return fmi2Error;
    c->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    /* FMI 2.0 section 2.1.5: the callbacks and their logger are required (with no logger nothing can say
     * why an instance is refused); allocateMemory and freeMemory are not used, stepFinished neither (this
     * FMU steps synchronously) */
    if (!functions || !functions->logger) return NULL;
    Instance early;   /* only to log through, before there is an instance */
    memset(&early, 0, sizeof early);
    early.logger = functions->logger;
    early.env = functions->componentEnvironment;
    early.name = (char *)(instanceName ? instanceName : "");
    if (!instanceName || !*instanceName) {
        emitf(&early, fmi2Error, "fmi2Instantiate: the instance name is %s; give every instance a non-empty name",
              instanceName ? "empty" : "NULL");
        return NULL;
    }
    if (!fmuGUID) {
        emitf(&early, fmi2Error, "fmi2Instantiate: fmuGUID is NULL; pass the guid of the FMU's modelDescription.xml");
        return NULL;
    }
    Instance *c = (Instance *)calloc(1, sizeof(Instance));
    if (!c) return NULL;
    c->state = ST_INSTANTIATED;
    c->name = dup_str(instanceName ? instanceName : "");
    c->guid = dup_str(fmuGUID ? fmuGUID : "");
    c->logger = functions ? functions->logger : NULL;
    c->env = functions ? functions->componentEnvironment : NULL;
    c->logging_on = loggingOn ? 1 : 0;
    c->visible = visible ? 1 : 0;
    c->resources = uri_to_path(fmuResourceLocation);
    if (!c->name || !c->guid || !c->resources) { free_instance(c); return NULL; }
    if (fmuType != fmi2CoSimulation) {
        emitf(c, fmi2Error, "fmi2Instantiate: this FMU supports co-simulation only (fmuType = %d)", (int)fmuType);
        free_instance(c);
        return NULL;
    }
    size_t n = strlen(c->resources) + 64;
    char *cfg_path = (char *)malloc(n);
    if (!cfg_path) { free_instance(c); return NULL; }
    snprintf(cfg_path, n, "%s/railfmu_native.json", c->resources);
    char *cfg = read_file(cfg_path);
    char *module = json_string(cfg, "module"), *cls = json_string(cfg, "class"), *guid = json_string(cfg, "guid");
    PyObject *mod = NULL;
    Instance *result = NULL;
    if (!cfg || !module || !cls) {
        emitf(c, fmi2Error, "fmi2Instantiate: cannot read %s (from fmuResourceLocation = %s); the FMU's "
              "resources are missing or the location is wrong", cfg_path, fmuResourceLocation ? fmuResourceLocation : "(null)");
        goto out;
    }
    if (guid && strcmp(guid, c->guid) != 0) {
        emitf(c, fmi2Error, "fmi2Instantiate: GUID %s does not match this FMU's %s; use the modelDescription.xml "
              "of this FMU", c->guid, guid);
        goto out;
    }
    if (!ensure_python(cfg_path, cfg)) {
        emitf(c, fmi2Fatal, "fmi2Instantiate: %s", py_problem);
        goto out;
    }
    {
        int gil = py.GILEnsure();
        PyObject *path = py.SysGetObject("path");   /* borrowed */
#ifdef _WIN32
        PyObject *res = py.UnicodeDecodeUTF8(c->resources, (Py_ssize_t)strlen(c->resources), "surrogateescape");
#else
        PyObject *res = py.UnicodeDecodeFSDefault(c->resources);
#endif
        if (path && res && py.SequenceContains(path, res) == 0) py.ListInsert(path, 0, res);
        py.ErrClear();
        if (res) py.DecRef(res);
        mod = py.ImportModule(module);
        if (mod) c->cls = py.GetAttrString(mod, cls);
        if (c->cls) c->slave = make_slave(c);
        if (c->slave) fill_cache(c);
        if (!c->slave) {
            report_exception(c, "fmi2Instantiate");
            emitf(c, fmi2Error, "fmi2Instantiate: could not create the slave %s.%s from %s in %s", module, cls,
                  c->resources, py_choice);
        } else {
            flush_log(c);
            announce(c);
            result = c;
        }
        if (mod) py.DecRef(mod);
        if (!result && c->cls) { py.DecRef(c->cls); c->cls = NULL; }
        py.GILRelease(gil);
    }
out:
    free(cfg_path); free(cfg); free(module); free(cls); free(guid);
    if (!result) free_instance(c);
    return result;
}

void fmi2FreeInstance(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!c) return;
    if (py_ready) {
        int gil = py.GILEnsure();
        drop_cache(c);
        if (c->slave) py.DecRef(c->slave);
        if (c->cls) py.DecRef(c->cls);
        py.GILRelease(gil);
    }
    free_instance(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    ENTER("fmi2SetupExperiment", ST_INSTANTIATED)
    PyObject *args = tuple(3, py.FloatFromDouble(startTime), stopTimeDefined ? py.FloatFromDouble(stopTime) : NULL,
                           toleranceDefined ? py.FloatFromDouble(tolerance) : NULL);
    LEAVE(status_of(c, fname, call(c, "setup_experiment", args), 0));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp) {
    ENTER("fmi2EnterInitializationMode", ST_INSTANTIATED)
    LEAVE(advance(c, status_of(c, fname, call(c, "enter_initialization_mode", NULL), 0), ST_INIT_MODE));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
    ENTER("fmi2ExitInitializationMode", ST_INIT_MODE)
    c->last_error[0] = 0;
    fmi2Status st = status_of(c, fname, call(c, "exit_initialization_mode", NULL), 0);
    if (st > fmi2Warning) {
        c->state = ST_ERROR;
        snprintf(c->error_reason, sizeof c->error_reason, "fmi2ExitInitializationMode failed: %s",
                 c->last_error[0] ? c->last_error : "no message");
    }
    LEAVE(advance(c, st, ST_STEP_COMPLETE));
}

fmi2Status fmi2Terminate(fmi2Component comp) {
    ENTER("fmi2Terminate", ST_STEP_COMPLETE)
    LEAVE(advance(c, status_of(c, fname, call(c, "terminate", NULL), 0), ST_TERMINATED));
}

fmi2Status fmi2Reset(fmi2Component comp) {
    ENTER("fmi2Reset", ST_ANY)
    PyObject *fresh = make_slave(c);
    if (!fresh) {
        report_exception(c, fname);
        LEAVE(fmi2Error);
    }
    drop_cache(c);
    py.DecRef(c->slave);
    c->slave = fresh;
    fill_cache(c);
    flush_log(c);
    c->error_reason[0] = 0;
    c->state = ST_INSTANTIATED;
    LEAVE(fmi2OK);
}

/* ------------------------------------------------------------------ values */
static PyObject *vr_list(const fmi2ValueReference vr[], size_t nvr) {
    PyObject *l = py.ListNew((Py_ssize_t)nvr);
    if (!l) return NULL;
    for (size_t i = 0; i < nvr; i++) py.ListSetItem(l, (Py_ssize_t)i, py.LongFromLong((long)vr[i]));
    return l;
}

/* slave.get_<kind>(vrs) -> a sequence of nvr values (new reference) or NULL after logging. */
static PyObject *get_values(Instance *c, const char *fn, const char *method, const fmi2ValueReference vr[], size_t nvr) {
    if (nvr > 0 && !vr) { emitf(c, fmi2Error, "%s: vr is NULL", fn); return NULL; }
    PyObject *r = call(c, method, tuple(1, vr_list(vr, nvr)));
    if (!r) { report_exception(c, fn); flush_log(c); return NULL; }
    Py_ssize_t n = py.SequenceSize(r);
    if (n != (Py_ssize_t)nvr) {
        py.ErrClear();
        emitf(c, fmi2Error, "%s: the slave returned %ld values for %lu value references", fn, (long)n, (unsigned long)nvr);
        py.DecRef(r);
        flush_log(c);
        return NULL;
    }
    return r;
}

/* fmi2GetReal from the value buffer, without Python: 1 if done, 0 if the slave's get_real must answer. */
static int buffer_get(Instance *c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    if (!c->buf || !(c->state & (ST_STEP_COMPLETE | ST_TERMINATED)) || (nvr > 0 && (!vr || !value))) return 0;
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] >= c->nslots || c->get_slot[vr[i]] < 0) return 0;
    for (size_t i = 0; i < nvr; i++) value[i] = c->buf[c->get_slot[vr[i]]];
    return 1;
}

/* fmi2SetReal of inputs into the value buffer, without Python: 1 if done, 0 if the slave's set_real must. */
static int buffer_set(Instance *c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    if (!c->buf || c->state != ST_STEP_COMPLETE || (nvr > 0 && (!vr || !value))) return 0;
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] >= c->nslots || c->set_slot[vr[i]] < 0) return 0;
    for (size_t i = 0; i < nvr; i++) {
        int k = c->set_slot[vr[i]];
        c->buf[k] = value[i];
        c->buf[(size_t)k + c->flag_offset] = 1.0;
    }
    return 1;
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    if (comp && py_ready && buffer_get((Instance *)comp, vr, nvr, value)) return fmi2OK;
    ENTER("fmi2GetReal", ST_GET)
    NEED_VALUES()
    PyObject *r = get_values(c, fname, "get_real", vr, nvr);
    if (!r) LEAVE(fmi2Error);
    fmi2Status st = fmi2OK;
    for (size_t i = 0; i < nvr; i++) {
        PyObject *o = py.SequenceGetItem(r, (Py_ssize_t)i);
        value[i] = o ? py.FloatAsDouble(o) : 0.0;
        if (o) py.DecRef(o);
        if (py.ErrOccurred()) { report_exception(c, fname); st = fmi2Error; break; }
    }
    py.DecRef(r);
    flush_log(c);
    LEAVE(got(c, fname, st));
}

fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    ENTER("fmi2GetInteger", ST_GET)
    NEED_VALUES()
    PyObject *r = get_values(c, fname, "get_integer", vr, nvr);
    if (!r) LEAVE(fmi2Error);
    fmi2Status st = fmi2OK;
    for (size_t i = 0; i < nvr; i++) {
        PyObject *o = py.SequenceGetItem(r, (Py_ssize_t)i);
        value[i] = o ? (fmi2Integer)py.LongAsLong(o) : 0;
        if (o) py.DecRef(o);
        if (py.ErrOccurred()) { report_exception(c, fname); st = fmi2Error; break; }
    }
    py.DecRef(r);
    flush_log(c);
    LEAVE(got(c, fname, st));
}

fmi2Status fmi2GetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    ENTER("fmi2GetBoolean", ST_GET)
    NEED_VALUES()
    PyObject *r = get_values(c, fname, "get_boolean", vr, nvr);
    if (!r) LEAVE(fmi2Error);
    fmi2Status st = fmi2OK;
    for (size_t i = 0; i < nvr; i++) {
        PyObject *o = py.SequenceGetItem(r, (Py_ssize_t)i);
        int t = o ? py.IsTrue(o) : -1;
        if (o) py.DecRef(o);
        if (t < 0) { report_exception(c, fname); st = fmi2Error; break; }
        value[i] = t ? fmi2True : fmi2False;
    }
    py.DecRef(r);
    flush_log(c);
    LEAVE(got(c, fname, st));
}

fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    ENTER("fmi2GetString", ST_GET)
    NEED_VALUES()
    PyObject *r = get_values(c, fname, "get_string", vr, nvr);
    if (!r) LEAVE(fmi2Error);
    free_strings(c);
    c->strings = (char **)calloc(nvr ? nvr : 1, sizeof(char *));
    fmi2Status st = c->strings ? fmi2OK : fmi2Error;
    for (size_t i = 0; st == fmi2OK && i < nvr; i++) {
        PyObject *o = py.SequenceGetItem(r, (Py_ssize_t)i);
        Py_ssize_t n = 0;
        const char *u = o ? py.UnicodeAsUTF8AndSize(o, &n) : NULL;
        if (!u) { report_exception(c, fname); st = fmi2Error; }
        else { c->strings[i] = dup_str(u); c->nstrings = i + 1; value[i] = c->strings[i]; }
        if (o) py.DecRef(o);
    }
    py.DecRef(r);
    flush_log(c);
    LEAVE(got(c, fname, st));
}

/* slave.set_<kind>(vrs, values); values (a list) is consumed. */
static fmi2Status set_values(Instance *c, const char *fn, const char *method, const fmi2ValueReference vr[],
                             size_t nvr, PyObject *values) {
    if (!values) { report_exception(c, fn); flush_log(c); return fmi2Error; }
    if (nvr > 0 && !vr) { py.DecRef(values); emitf(c, fmi2Error, "%s: vr is NULL", fn); return fmi2Error; }
    return status_of(c, fn, call(c, method, tuple(2, vr_list(vr, nvr), values)), 0);
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    if (comp && py_ready && buffer_set((Instance *)comp, vr, nvr, value)) return fmi2OK;
    ENTER("fmi2SetReal", ST_SET)
    NEED_VALUES()
    PyObject *l = py.ListNew((Py_ssize_t)nvr);
    for (size_t i = 0; l && i < nvr; i++) py.ListSetItem(l, (Py_ssize_t)i, py.FloatFromDouble(value[i]));
    LEAVE(set_values(c, fname, "set_real", vr, nvr, l));
}

fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    ENTER("fmi2SetInteger", ST_SET)
    NEED_VALUES()
    PyObject *l = py.ListNew((Py_ssize_t)nvr);
    for (size_t i = 0; l && i < nvr; i++) py.ListSetItem(l, (Py_ssize_t)i, py.LongFromLong((long)value[i]));
    LEAVE(set_values(c, fname, "set_integer", vr, nvr, l));
}

fmi2Status fmi2SetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    ENTER("fmi2SetBoolean", ST_SET)
    NEED_VALUES()
    PyObject *l = py.ListNew((Py_ssize_t)nvr);
    for (size_t i = 0; l && i < nvr; i++) py.ListSetItem(l, (Py_ssize_t)i, py.BoolFromLong(value[i] ? 1 : 0));
    LEAVE(set_values(c, fname, "set_boolean", vr, nvr, l));
}

fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    ENTER("fmi2SetString", ST_SET)
    NEED_VALUES()
    PyObject *l = py.ListNew((Py_ssize_t)nvr);
    for (size_t i = 0; l && i < nvr; i++) {
        const char *s = value[i] ? value[i] : "";
        PyObject *u = py.UnicodeDecodeUTF8(s, (Py_ssize_t)strlen(s), "strict");
        if (!u) {   /* not UTF-8: an error the host can act on, not a crash */
            report_exception(c, fname);
            emitf(c, fmi2Error, "fmi2SetString: the value for value reference %u is not valid UTF-8; nothing set",
                  vr ? vr[i] : 0u);
            py.DecRef(l);
            LEAVE(fmi2Error);
        }
        py.ListSetItem(l, (Py_ssize_t)i, u);
    }
    LEAVE(set_values(c, fname, "set_string", vr, nvr, l));
}

/* ------------------------------------------------------------------ FMU state */
fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate) {
    ENTER("fmi2GetFMUstate", ST_ANY)
    if (!FMUstate) LEAVE(fmi2Error);
    PyObject *s = call(c, "_get_fmu_state", NULL);
    if (!s) { report_exception(c, fname); flush_log(c); LEAVE(fmi2Error); }
    State *st = (State *)*FMUstate;
    if (st) {   /* overwrite a state the host hands back */
        if (st->state) py.DecRef(st->state);
        if (st->bytes) py.DecRef(st->bytes);
        st->bytes = NULL;
    } else {
        st = (State *)calloc(1, sizeof(State));
        if (!st) { py.DecRef(s); LEAVE(fmi2Error); }
    }
    st->state = s;
    *FMUstate = st;
    flush_log(c);
    LEAVE(fmi2OK);
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate FMUstate) {
    ENTER("fmi2SetFMUstate", ST_ANY)
    State *st = (State *)FMUstate;
    if (!st || !st->state) { emitf(c, fmi2Error, "fmi2SetFMUstate: no state given"); LEAVE(fmi2Error); }
    py.IncRef(st->state);
    fmi2Status r = status_of(c, fname, call(c, "_set_fmu_state", tuple(1, st->state)), 0);
    if (r <= fmi2Warning) {   /* the instance is where the saved state was */
        c->state = slave_state(c);
        c->error_reason[0] = 0;
    }
    LEAVE(r);
}

fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate) {
    ENTER("fmi2FreeFMUstate", ST_ANY)
    if (FMUstate && *FMUstate) {
        State *st = (State *)*FMUstate;
        if (st->state) py.DecRef(st->state);
        if (st->bytes) py.DecRef(st->bytes);
        free(st);
        *FMUstate = NULL;
    }
    LEAVE(fmi2OK);
}

static int state_bytes(Instance *c, const char *fn, State *st) {
    if (!st || !st->state) { emitf(c, fmi2Error, "%s: no state given", fn); return 0; }
    if (st->bytes) return 1;
    py.IncRef(st->state);
    PyObject *b = call(c, "_fmu_state_to_bytes", tuple(1, st->state));
    char *p = NULL;
    Py_ssize_t n = 0;
    if (!b || py.BytesAsStringAndSize(b, &p, &n) < 0) {
        report_exception(c, fn);
        if (b) py.DecRef(b);
        flush_log(c);
        return 0;
    }
    st->bytes = b;
    return 1;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate FMUstate, size_t *size) {
    ENTER("fmi2SerializedFMUstateSize", ST_ANY)
    State *st = (State *)FMUstate;
    if (!size || !state_bytes(c, fname, st)) LEAVE(fmi2Error);
    char *p = NULL;
    Py_ssize_t n = 0;
    py.BytesAsStringAndSize(st->bytes, &p, &n);
    *size = (size_t)n;
    LEAVE(fmi2OK);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    ENTER("fmi2SerializeFMUstate", ST_ANY)
    State *st = (State *)FMUstate;
    if (!state_bytes(c, fname, st)) LEAVE(fmi2Error);
    char *p = NULL;
    Py_ssize_t n = 0;
    py.BytesAsStringAndSize(st->bytes, &p, &n);
    if ((size_t)n > size || (!serializedState && n > 0)) {
        emitf(c, fmi2Error, "fmi2SerializeFMUstate: the buffer holds %lu bytes, the state needs %ld",
              (unsigned long)size, (long)n);
        LEAVE(fmi2Error);
    }
    memcpy(serializedState, p, (size_t)n);
    LEAVE(fmi2OK);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    ENTER("fmi2DeSerializeFMUstate", ST_ANY)
    if (!FMUstate || (!serializedState && size)) LEAVE(fmi2Error);
    PyObject *b = py.BytesFromStringAndSize(serializedState ? serializedState : "", (Py_ssize_t)size);
    PyObject *s = b ? call(c, "_fmu_state_from_bytes", tuple(1, b)) : NULL;
    if (!s) { report_exception(c, fname); flush_log(c); LEAVE(fmi2Error); }
    State *st = (State *)calloc(1, sizeof(State));
    if (!st) { py.DecRef(s); LEAVE(fmi2Error); }
    st->state = s;
    *FMUstate = st;
    flush_log(c);
    LEAVE(fmi2OK);
}

/* ------------------------------------------------------------------ co-simulation */
fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    if (comp && py_ready && native_step((Instance *)comp, currentCommunicationPoint, communicationStepSize))
        return fmi2OK;
    ENTER("fmi2DoStep", ST_STEP_COMPLETE)
    PyObject *args = tuple(2, py.FloatFromDouble(currentCommunicationPoint), py.FloatFromDouble(communicationStepSize));
    fmi2Status st = status_of(c, fname, call(c, "do_step", args), 1);
    refresh_step(c);
    LEAVE(st);
}

fmi2Status fmi2CancelStep(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!c) return fmi2Error;
    emitf(c, fmi2Error, "fmi2CancelStep is not allowed in state %s: it is allowed in stepInProgress only, which this "
          "FMU never is in (it steps synchronously); there is no step to cancel", state_name(c->state));
    return fmi2Error;
}

static fmi2Status unsupported(fmi2Component comp, const char *fn) {
    ENTER(fn, ST_ANY)
    emitf(c, fmi2Error, "%s is not supported by this FMU (see its modelDescription.xml capabilities)", fn);
    LEAVE(fmi2Error);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

/* fmi2GetXXXStatus ask about an asynchronous step, which this FMU never has: fmi2Discard ("not able to
 * return the required status information", FMI 2.0 section 4.2.3) where the call is allowed. */
static fmi2Status no_status(fmi2Component comp, const char *fn) {
    Instance *c = (Instance *)comp;
    if (!c) return fmi2Error;
    return allowed(c, fn, ST_STEP_COMPLETE | ST_TERMINATED) ? fmi2Discard : fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetRealStatus");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetBooleanStatus");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStringStatus");
}
