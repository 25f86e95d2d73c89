/* The master's tick loop in C: orchestrator.engine._tickloop (built at install, optional).
 *
 * One Loop holds, per node in the algorithm's order, what the Python loop of
 * orchestrator/engine/algorithm.py reads on every tick (orchestrator/engine/native.py
 * makes it from the nodes): the pulls (element addresses and type codes, with factor and
 * offset), the batched sets (the discrete ones made only when a value changed), the raw
 * doStep, the hot gets and the float gets summed for the NaN/inf check (the cold gets and
 * their check on recorded ticks: Loop.refresh; a result row: Loop.record). A batch or
 * step of an FMU is one call through the FMU's C function pointer (taken from fmpy's
 * ctypes functions); an in-process model's batches go straight through the model's
 * __dict__ and its step through the model's own step (and input check); anything else
 * through its Python call() and do_step in the same loop. Loop.run(tick, end) steps ticks tick..end-1 and returns end; on a
 * non-OK status, a NaN, a signal or a Python exception it returns with the exception
 * raised by the same Python code the Python loop calls (slave.check, node.check_finite,
 * the signal handlers), Loop.tick holding the tick reached.
 *
 * The GIL is released around every native FMI call, as ctypes does: an FMU that calls
 * back from another thread, the reaper thread of orchestrator/engine/signals.py and
 * worker threads run meanwhile; PyErr_CheckSignals follows every call, so that a signal
 * stops the loop where the Python loop would stop. Compiled with -ffp-contract=off:
 * source * factor + offset and start + k * step round as Python's do.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

/* The FMI signatures (every values pointer is passed as a pointer: one signature per call
 * kind serves every type). */
typedef int (*fmi2_step_t)(void *, double, double, int);
typedef int (*fmi2_batch_t)(void *, const unsigned int *, size_t, void *);
typedef int (*fmi3_step_t)(void *, double, double, bool, bool *, bool *, bool *, double *);
typedef int (*fmi3_batch_t)(void *, const unsigned int *, size_t, void *, size_t);

/* The layout of the node specs Loop takes (orchestrator/engine/native.py: LAYOUT): raised
 * with every change of parse_node, parse_batches or parse_checks. */
#define LAYOUT 2

enum { VIA_PYTHON = 0, VIA_DICT = 1, VIA_FMI2 = 2, VIA_FMI3 = 3, VIA_MODEL = 4 };
/* element types (orchestrator/engine/native.py: CODES) */
enum { T_F64, T_F32, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_I64, T_U64, T_BOOL };

typedef struct {
    int via, setter, code;
    void *fn, *component;
    const unsigned int *vr;
    size_t n, nbytes;
    char *values;
    char *last;       /* a discrete set: the values it last set (NULL: always set) */
    int has_last;
    PyObject *call;   /* VIA_PYTHON: call() -> status */
    PyObject *dict;   /* VIA_DICT: the model's attributes ... */
    PyObject *names;  /* ... and the names of the batch's values (a tuple) */
    PyObject *to_bool;/* VIA_DICT set of a bool-typed variable */
    PyObject *function; /* its FMI function's name, named in errors */
} Batch;

typedef struct {
    char *dst, *src;
    int dcode, scode, scaled;
    double factor, offset;
} Pull;

/* a float get checked for NaN/inf: its values summed (as doubles, as Python's sum does),
 * and on a non-finite sum node.check_finite(time, batch, names) names the variable */
typedef struct {
    const char *values;
    int code; /* T_F64 or T_F32 */
    Py_ssize_t count;
    PyObject *batch, *names;
} Check;

typedef struct {
    PyObject *node, *slave, *step_function, *do_step, *h_obj;
    PyObject *check_inputs, *model_step; /* VIA_MODEL: the model's own calls */
    int via;
    void *step_fn, *component;
    long long multiple;
    double h;
    Pull *pulls;
    Py_ssize_t npulls;
    Batch *sets, *gets;
    Py_ssize_t nsets, ngets;
    Check *checks;         /* the hot float gets summed for the NaN/inf check */
    Py_ssize_t nchecks;
    Batch *cold;           /* the gets read on recorded ticks only (Loop.refresh) */
    Py_ssize_t ncold;
    Check *cold_checks;    /* the cold float gets, checked there */
    Py_ssize_t ncold_checks;
    int stepped, fresh;
    long long ns_set, ns_step, ns_get, steps; /* with profiling: wall ns in each part */
} Node;

/* one recorded slice: count values from src into the row's columns first.. */
typedef struct {
    const char *src;
    int code;
    Py_ssize_t count, first;
} Slice;

typedef struct {
    PyObject_HEAD
    Node *nodes;
    Py_ssize_t n;
    Py_ssize_t *order; /* the nodes in declaration order (refresh) */
    Slice *slices;
    Py_ssize_t nslices;
    int jacobi;
    double start, step;
    long long ticks, tail, tick;
    Py_ssize_t current;
    int profiling;
    long long ns_run; /* with profiling: wall ns in run() */
    PyObject *watch_start, *watch_stop, *keep;
} Loop;

static long long now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static PyObject *s_check, *s_check_finite, *s_fresh, *s_terminate, *s_failed, *s_step_error;

/* -- values ------------------------------------------------------------------------------- */

static int is_float(int code) { return code == T_F64 || code == T_F32; }

static double read_double(const char *p, int code)
{
    return code == T_F64 ? *(const double *)p : (double)*(const float *)p;
}

static long long read_int(const char *p, int code)
{
    switch (code) {
    case T_I8: return *(const int8_t *)p;
    case T_U8: return *(const uint8_t *)p;
    case T_I16: return *(const int16_t *)p;
    case T_U16: return *(const uint16_t *)p;
    case T_I32: return *(const int32_t *)p;
    case T_U32: return *(const uint32_t *)p;
    case T_I64: return *(const int64_t *)p;
    case T_U64: return (long long)*(const uint64_t *)p;
    case T_BOOL: return *(const unsigned char *)p != 0;
    }
    return 0;
}

static void write_int(char *p, int code, long long v)
{
    switch (code) {
    case T_I8: *(int8_t *)p = (int8_t)v; break;
    case T_U8: *(uint8_t *)p = (uint8_t)v; break;
    case T_I16: *(int16_t *)p = (int16_t)v; break;
    case T_U16: *(uint16_t *)p = (uint16_t)v; break;
    case T_I32: *(int32_t *)p = (int32_t)v; break;
    case T_U32: *(uint32_t *)p = (uint32_t)v; break;
    case T_I64: *(int64_t *)p = (int64_t)v; break;
    case T_U64: *(uint64_t *)p = (uint64_t)v; break;
    case T_BOOL: *(bool *)p = v != 0; break;
    }
}

static void pull(const Pull *p)
{
    if (p->dcode == T_F64 && p->scode == T_F64) {
        double v = *(const double *)p->src;
        *(double *)p->dst = p->scaled ? v * p->factor + p->offset : v;
    } else if (is_float(p->dcode)) { /* a Real family: F32 <-> F64 */
        double v = read_double(p->src, p->scode);
        if (p->scaled)
            v = v * p->factor + p->offset;
        if (p->dcode == T_F64)
            *(double *)p->dst = v;
        else
            *(float *)p->dst = (float)v;
    } else {
        write_int(p->dst, p->dcode, read_int(p->src, p->scode));
    }
}

/* -- batches ------------------------------------------------------------------------------ */

static int status_of(PyObject *result)
{
    if (result == NULL)
        return -1;
    long status = PyLong_AsLong(result);
    Py_DECREF(result);
    if (status == -1 && PyErr_Occurred())
        return -1;
    return (int)status;
}

/* A model slave's batch: its values to or from the model's attribute dictionary, as
 * orchestrator/fmi/model_slave.py's ModelBatch does in Python. */
static int dict_call(Batch *b)
{
    Py_ssize_t i, n = (Py_ssize_t)b->n;
    size_t size = b->n ? b->nbytes / b->n : 0;
    for (i = 0; i < n; i++) {
        PyObject *name = PyTuple_GET_ITEM(b->names, i);
        char *slot = b->values + (size_t)i * size;
        if (b->setter) {
            PyObject *value;
            if (is_float(b->code))
                value = PyFloat_FromDouble(read_double(slot, b->code));
            else if (b->to_bool == Py_True)
                value = PyBool_FromLong(read_int(slot, b->code) != 0);
            else if (b->code == T_U64)
                value = PyLong_FromUnsignedLongLong(*(uint64_t *)slot);
            else
                value = PyLong_FromLongLong(read_int(slot, b->code));
            if (value == NULL || PyDict_SetItem(b->dict, name, value) < 0) {
                Py_XDECREF(value);
                return -1;
            }
            Py_DECREF(value);
        } else {
            PyObject *value = PyDict_GetItemWithError(b->dict, name);
            if (value == NULL) {
                if (!PyErr_Occurred())
                    PyErr_SetObject(PyExc_KeyError, name);
                return -1;
            }
            if (is_float(b->code)) {
                double v = PyFloat_AsDouble(value);
                if (v == -1.0 && PyErr_Occurred())
                    return -1;
                if (b->code == T_F64)
                    *(double *)slot = v;
                else
                    *(float *)slot = (float)v;
            } else { /* int(value), then stored as ctypes stores an int */
                PyObject *number = PyNumber_Long(value);
                if (number == NULL)
                    return -1;
                if (b->code == T_BOOL) {
                    int truth = PyObject_IsTrue(number);
                    Py_DECREF(number);
                    if (truth < 0)
                        return -1;
                    *(bool *)slot = truth;
                } else {
                    unsigned long long bits = PyLong_AsUnsignedLongLongMask(number);
                    Py_DECREF(number);
                    if (bits == (unsigned long long)-1 && PyErr_Occurred())
                        return -1;
                    write_int(slot, b->code, (long long)bits);
                }
            }
        }
    }
    return 0;
}

/* One batch's call; the FMI status, or -1 with a Python exception. */
static int batch_call(Batch *b)
{
    int status;
    switch (b->via) {
    case VIA_FMI2:
        Py_BEGIN_ALLOW_THREADS
        status = ((fmi2_batch_t)b->fn)(b->component, b->vr, b->n, b->values);
        Py_END_ALLOW_THREADS
        return PyErr_CheckSignals() < 0 ? -1 : status;
    case VIA_FMI3:
        Py_BEGIN_ALLOW_THREADS
        status = ((fmi3_batch_t)b->fn)(b->component, b->vr, b->n, b->values, b->n);
        Py_END_ALLOW_THREADS
        return PyErr_CheckSignals() < 0 ? -1 : status;
    case VIA_DICT:
        return dict_call(b) < 0 ? -1 : 0;
    default:
        return status_of(PyObject_CallNoArgs(b->call));
    }
}

/* slave.check(function, status, time), which raises for a status worse than warning. */
static int fail(Node *node, PyObject *function, int status, double time)
{
    PyObject *s = PyLong_FromLong(status), *t = PyFloat_FromDouble(time), *r = NULL;
    if (s != NULL && t != NULL)
        r = PyObject_CallMethodObjArgs(node->slave, s_check, function, s, t, NULL);
    Py_XDECREF(s);
    Py_XDECREF(t);
    if (r != NULL) { /* check did not raise: it must have */
        Py_DECREF(r);
        PyErr_Format(PyExc_RuntimeError, "status %d of %S was not raised", status, function);
    }
    return -1;
}

/* -- the steps ---------------------------------------------------------------------------- */

/* An in-process model's step, as orchestrator/fmi/model_slave.py's ModelSlave._step does it:
 * after a failure the slave's own step (which refuses); else the input check and the
 * model's step, an Exception becoming the slave's step_error(t, error) (a discard). */
static int model_step(Node *node, double t)
{
    PyObject *failed = PyObject_GetAttr(node->slave, s_failed), *args[2], *r;
    int refused;
    if (failed == NULL)
        return -1;
    refused = PyObject_IsTrue(failed);
    Py_DECREF(failed);
    if (refused < 0)
        return -1;
    args[0] = PyFloat_FromDouble(t);
    args[1] = node->h_obj;
    if (args[0] == NULL)
        return -1;
    if (refused) {
        int status = status_of(PyObject_Vectorcall(node->do_step, args, 2, NULL));
        Py_DECREF(args[0]);
        return status;
    }
    r = node->check_inputs == Py_None ? Py_NewRef(Py_None)
                                      : PyObject_CallNoArgs(node->check_inputs);
    if (r != NULL) {
        Py_DECREF(r);
        r = PyObject_Vectorcall(node->model_step, args, 2, NULL);
    }
    if (r != NULL) {
        Py_DECREF(r);
        Py_DECREF(args[0]);
        return 0;
    }
    if (!PyErr_ExceptionMatches(PyExc_Exception)) { /* KeyboardInterrupt and the like */
        Py_DECREF(args[0]);
        return -1;
    }
    {
        PyObject *type, *value, *traceback;
        PyErr_Fetch(&type, &value, &traceback);
        PyErr_NormalizeException(&type, &value, &traceback);
        if (traceback != NULL)
            PyException_SetTraceback(value, traceback);
        r = PyObject_CallMethodObjArgs(node->slave, s_step_error, args[0], value, NULL);
        Py_XDECREF(type);
        Py_XDECREF(value);
        Py_XDECREF(traceback);
        Py_DECREF(args[0]);
        return status_of(r);
    }
}

static int set_and_step(Loop *self, Py_ssize_t index, double t)
{
    Node *node = &self->nodes[index];
    Py_ssize_t i;
    int status;
    long long t0 = self->profiling ? now_ns() : 0, t1 = 0;
    self->current = index;
    for (i = 0; i < node->npulls; i++)
        pull(&node->pulls[i]);
    for (i = 0; i < node->nsets; i++) {
        Batch *b = &node->sets[i];
        if (b->last != NULL) { /* Integer/Boolean: set only what changed */
            if (b->has_last && memcmp(b->values, b->last, b->nbytes) == 0)
                continue;
            memcpy(b->last, b->values, b->nbytes);
            b->has_last = 1;
        }
        status = batch_call(b);
        if (status < 0)
            return -1;
        if (status > 1)
            return fail(node, b->function, status, t);
    }
    if (self->profiling) {
        t1 = now_ns();
        node->ns_set += t1 - t0;
    }
    if (node->via == VIA_FMI2) {
        Py_BEGIN_ALLOW_THREADS
        status = ((fmi2_step_t)node->step_fn)(node->component, t, node->h, 1);
        Py_END_ALLOW_THREADS
        node->stepped = node->fresh = 1;
        if (PyErr_CheckSignals() < 0)
            return -1;
    } else if (node->via == VIA_FMI3) {
        bool event = false, terminate = false, early = false;
        double last = 0.0;
        Py_BEGIN_ALLOW_THREADS
        status = ((fmi3_step_t)node->step_fn)(node->component, t, node->h, true, &event,
                                              &terminate, &early, &last);
        Py_END_ALLOW_THREADS
        node->stepped = node->fresh = 1;
        if (terminate && PyObject_SetAttr(node->slave, s_terminate, Py_True) < 0)
            return -1;
        if (PyErr_CheckSignals() < 0)
            return -1;
    } else if (node->via == VIA_MODEL) {
        status = model_step(node, t);
        node->stepped = node->fresh = 1;
        if (status < 0)
            return -1;
    } else {
        PyObject *args[2] = {PyFloat_FromDouble(t), node->h_obj};
        if (args[0] == NULL)
            return -1;
        status = status_of(PyObject_Vectorcall(node->do_step, args, 2, NULL));
        Py_DECREF(args[0]);
        node->stepped = node->fresh = 1;
        if (status < 0)
            return -1;
    }
    if (self->profiling) {
        node->ns_step += now_ns() - t1;
        node->steps++;
    }
    if (status > 1)
        return fail(node, node->step_function, status, t);
    return 0;
}

/* The NaN/inf check of ``checks`` (node.check_finite raises, naming the first non-finite
 * value, at ``time``); -1 with that exception. */
static int check_all(Node *node, const Check *checks, Py_ssize_t n, double time)
{
    Py_ssize_t c, i;
    for (c = 0; c < n; c++) {
        const Check *check = &checks[c];
        double total = 0.0;
        if (check->code == T_F64)
            for (i = 0; i < check->count; i++)
                total += ((const double *)check->values)[i];
        else
            for (i = 0; i < check->count; i++)
                total += (double)((const float *)check->values)[i];
        if (total - total != 0.0) { /* NaN or infinity somewhere: named by the node */
            PyObject *w = PyFloat_FromDouble(time), *r = NULL;
            if (w != NULL)
                r = PyObject_CallMethodObjArgs(node->node, s_check_finite, w, check->batch,
                                               check->names, NULL);
            Py_XDECREF(w);
            if (r == NULL)
                return -1;
            Py_DECREF(r);
        }
    }
    return 0;
}

static int get(Loop *self, Py_ssize_t index, long long k)
{
    Node *node = &self->nodes[index];
    double t = self->start + (double)k * self->step;
    Py_ssize_t i;
    long long t0 = self->profiling ? now_ns() : 0;
    for (i = 0; i < node->ngets; i++) {
        int status = batch_call(&node->gets[i]);
        if (status < 0)
            return -1;
        if (status > 1)
            return fail(node, node->gets[i].function, status, t);
    }
    if (node->nchecks &&
        check_all(node, node->checks, node->nchecks,
                  self->start + (double)(k + node->multiple) * self->step) < 0)
        return -1;
    if (self->profiling)
        node->ns_get += now_ns() - t0;
    return 0;
}

static int due(Loop *self, Node *node, long long k)
{
    return k % node->multiple == 0 && (k <= self->tail || k + node->multiple <= self->ticks);
}

static int one_tick(Loop *self, long long k)
{
    double t = self->start + (double)k * self->step;
    Py_ssize_t i;
    for (i = 0; i < self->n; i++) {
        if (!due(self, &self->nodes[i], k))
            continue;
        if (set_and_step(self, i, t) < 0)
            return -1;
        if (!self->jacobi && get(self, i, k) < 0)
            return -1;
    }
    if (self->jacobi) {
        for (i = 0; i < self->n; i++) {
            if (!due(self, &self->nodes[i], k))
                continue;
            self->current = i;
            if (get(self, i, k) < 0)
                return -1;
        }
    }
    return 0;
}

/* node.fresh = True for every node stepped since the last sync (the recorder reads the cold
 * gets of those only); keeps a pending exception. */
static void sync_fresh(Loop *self)
{
    PyObject *type, *value, *traceback;
    Py_ssize_t i;
    PyErr_Fetch(&type, &value, &traceback);
    for (i = 0; i < self->n; i++) {
        if (self->nodes[i].stepped) {
            self->nodes[i].stepped = 0;
            if (PyObject_SetAttr(self->nodes[i].node, s_fresh, Py_True) < 0)
                PyErr_Clear();
        }
    }
    PyErr_Restore(type, value, traceback);
}

static PyObject *Loop_run(Loop *self, PyObject *args)
{
    long long tick, end;
    int failed = 0;
    long long started;
    if (!PyArg_ParseTuple(args, "LL", &tick, &end))
        return NULL;
    started = self->profiling ? now_ns() : 0;
    self->tick = tick;
    while (self->tick < end) {
        if (self->watch_start != Py_None) {
            PyObject *r = PyObject_CallNoArgs(self->watch_start);
            if (r == NULL) {
                failed = 1;
                break;
            }
            Py_DECREF(r);
        }
        if (one_tick(self, self->tick) < 0) {
            failed = 1;
            break;
        }
        if (self->watch_stop != Py_None) {
            PyObject *r = PyObject_CallNoArgs(self->watch_stop);
            if (r == NULL) {
                failed = 1;
                break;
            }
            Py_DECREF(r);
        }
        self->tick++;
    }
    sync_fresh(self);
    if (self->profiling)
        self->ns_run += now_ns() - started;
    if (failed)
        return NULL;
    return PyLong_FromLongLong(self->tick);
}

/* Loop.refresh(time): the cold gets of every node stepped since they were last read, in
 * declaration order, as orchestrator/engine/node.py's read_cold does (node.fresh follows). */
static PyObject *Loop_refresh(Loop *self, PyObject *arg)
{
    double time = PyFloat_AsDouble(arg);
    Py_ssize_t k, i;
    if (time == -1.0 && PyErr_Occurred())
        return NULL;
    for (k = 0; k < self->n; k++) {
        Node *node = &self->nodes[self->order[k]];
        if (!node->fresh)
            continue;
        node->fresh = 0;
        if (PyObject_SetAttr(node->node, s_fresh, Py_False) < 0)
            return NULL;
        for (i = 0; i < node->ncold; i++) {
            int status = batch_call(&node->cold[i]);
            if (status < 0)
                return NULL;
            if (status > 1) {
                fail(node, node->cold[i].function, status, time);
                return NULL;
            }
        }
        if (check_all(node, node->cold_checks, node->ncold_checks, time) < 0)
            return NULL;
    }
    Py_RETURN_NONE;
}

/* Loop.record(row address, time): row[0] = time and every recorded slice into its columns,
 * as doubles (numpy's casts: the same values). */
static PyObject *Loop_record(Loop *self, PyObject *args)
{
    PyObject *where;
    double time, *row;
    Py_ssize_t s, i;
    if (!PyArg_ParseTuple(args, "Od", &where, &time))
        return NULL;
    if ((row = PyLong_AsVoidPtr(where)) == NULL)
        return NULL;
    row[0] = time;
    for (s = 0; s < self->nslices; s++) {
        const Slice *slice = &self->slices[s];
        double *out = row + slice->first;
        if (slice->code == T_F64) {
            memcpy(out, slice->src, (size_t)slice->count * sizeof(double));
            continue;
        }
        for (i = 0; i < slice->count; i++) {
            if (slice->code == T_F32)
                out[i] = (double)((const float *)slice->src)[i];
            else if (slice->code == T_U64)
                out[i] = (double)((const uint64_t *)slice->src)[i];
            else {
                size_t size = slice->code == T_BOOL || slice->code == T_I8 || slice->code == T_U8
                                  ? 1 : slice->code == T_I16 || slice->code == T_U16 ? 2
                                  : slice->code == T_I32 || slice->code == T_U32 ? 4 : 8;
                out[i] = (double)read_int(slice->src + (size_t)i * size, slice->code);
            }
        }
    }
    Py_RETURN_NONE;
}

/* Loop.set_record([(address, code, count, first column), ...]): what record copies. */
static PyObject *Loop_set_record(Loop *self, PyObject *arg)
{
    Py_ssize_t s, n;
    Slice *slices;
    if (!PyList_Check(arg)) {
        PyErr_SetString(PyExc_TypeError, "expected a list of slices");
        return NULL;
    }
    n = PyList_GET_SIZE(arg);
    if ((slices = PyMem_Calloc(n ? n : 1, sizeof(Slice))) == NULL)
        return PyErr_NoMemory();
    for (s = 0; s < n; s++) {
        PyObject *src;
        if (!PyArg_ParseTuple(PyList_GET_ITEM(arg, s), "Oinn", &src, &slices[s].code,
                              &slices[s].count, &slices[s].first)) {
            PyMem_Free(slices);
            return NULL;
        }
        slices[s].src = PyLong_AsVoidPtr(src);
    }
    PyMem_Free(self->slices);
    self->slices = slices;
    self->nslices = n;
    if (PyList_Append(self->keep, arg) < 0)
        return NULL;
    Py_RETURN_NONE;
}

/* -- building ----------------------------------------------------------------------------- */

static void *address(PyObject *o)
{
    return o == Py_None ? NULL : PyLong_AsVoidPtr(o);
}

static void free_node(Node *node)
{
    Py_ssize_t i;
    PyMem_Free(node->pulls);
    for (i = 0; i < node->nsets; i++)
        PyMem_Free(node->sets[i].last);
    PyMem_Free(node->sets);
    PyMem_Free(node->gets);
    PyMem_Free(node->cold);
    PyMem_Free(node->checks);
    PyMem_Free(node->cold_checks);
    Py_XDECREF(node->h_obj);
}

/* pulls: [(dst address, dst code, src address, src code, scaled, factor, offset), ...] */
static int parse_pulls(Node *node, PyObject *list)
{
    Py_ssize_t i, n = PyList_Size(list);
    Pull *pulls;
    if (n < 0)
        return -1;
    pulls = PyMem_Calloc(n ? n : 1, sizeof(Pull));
    if (pulls == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (i = 0; i < n; i++) {
        PyObject *dst, *src;
        Pull *p = &pulls[i];
        if (!PyArg_ParseTuple(PyList_GET_ITEM(list, i), "OiOipdd", &dst, &p->dcode, &src,
                              &p->scode, &p->scaled, &p->factor, &p->offset)) {
            PyMem_Free(pulls);
            return -1;
        }
        p->dst = address(dst);
        p->src = address(src);
    }
    PyMem_Free(node->pulls);
    node->pulls = pulls;
    node->npulls = n;
    return 0;
}

/* batches: [(via, setter, code, fn, component, vr, n, values, nbytes, discrete, call, dict,
 * names, to_bool, function), ...] */
static int parse_batches(PyObject *list, Batch **out, Py_ssize_t *count)
{
    Py_ssize_t i, n = PyList_Size(list);
    Batch *batches;
    if (n < 0)
        return -1;
    batches = PyMem_Calloc(n ? n : 1, sizeof(Batch));
    if (batches == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    *out = batches;
    *count = 0;
    for (i = 0; i < n; i++) {
        Batch *b = &batches[i];
        PyObject *fn, *component, *vr, *values;
        Py_ssize_t size, nbytes;
        int discrete;
        if (!PyArg_ParseTuple(PyList_GET_ITEM(list, i), "iiiOOOnOnpOOOOO", &b->via, &b->setter,
                              &b->code, &fn, &component, &vr, &size, &values, &nbytes,
                              &discrete, &b->call, &b->dict, &b->names, &b->to_bool,
                              &b->function))
            return -1;
        b->fn = address(fn);
        b->component = address(component);
        b->vr = address(vr);
        b->values = address(values);
        b->n = (size_t)size;
        b->nbytes = (size_t)nbytes;
        if (b->via == VIA_DICT && (!PyDict_Check(b->dict) || !PyTuple_Check(b->names) ||
                                   PyTuple_GET_SIZE(b->names) != size)) {
            PyErr_SetString(PyExc_TypeError, "a dictionary batch needs a dict and a tuple");
            return -1;
        }
        if (discrete && (b->last = PyMem_Calloc(nbytes ? nbytes : 1, 1)) == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        *count = i + 1;
    }
    return 0;
}

/* checks: [(values address, type code, count, batch, names), ...] */
static int parse_checks(PyObject *list, Check **out, Py_ssize_t *count)
{
    Py_ssize_t i, n = PyList_Size(list);
    if (n < 0)
        return -1;
    if ((*out = PyMem_Calloc(n ? n : 1, sizeof(Check))) == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (i = 0; i < n; i++) {
        Check *c = &(*out)[i];
        PyObject *values;
        if (!PyArg_ParseTuple(PyList_GET_ITEM(list, i), "OinOO", &values, &c->code, &c->count,
                              &c->batch, &c->names))
            return -1;
        if (c->code != T_F64 && c->code != T_F32) {
            PyErr_SetString(PyExc_ValueError, "a checked get holds doubles or floats");
            return -1;
        }
        c->values = address(values);
        *count = i + 1;
    }
    return 0;
}

/* node: (node, slave, step_function, do_step, via, step fn, component, multiple, h, pulls,
 * sets, gets, hot checks, check_inputs or None, model_step or None, cold gets, cold
 * checks) */
static int parse_node(Node *node, PyObject *spec)
{
    PyObject *step_fn, *component, *pulls, *sets, *gets, *checks, *cold, *cold_checks;
    if (!PyArg_ParseTuple(spec, "OOOOiOOLdOOOO!OOOO!", &node->node, &node->slave,
                          &node->step_function, &node->do_step, &node->via, &step_fn,
                          &component, &node->multiple, &node->h, &pulls, &sets, &gets,
                          &PyList_Type, &checks, &node->check_inputs, &node->model_step, &cold,
                          &PyList_Type, &cold_checks))
        return -1;
    node->fresh = 1;
    if (parse_checks(checks, &node->checks, &node->nchecks) < 0 ||
        parse_checks(cold_checks, &node->cold_checks, &node->ncold_checks) < 0)
        return -1;
    if (parse_batches(cold, &node->cold, &node->ncold) < 0)
        return -1;
    if (node->multiple < 1) {
        PyErr_SetString(PyExc_ValueError, "a step multiple must be at least 1");
        return -1;
    }
    node->step_fn = address(step_fn);
    node->component = address(component);
    if ((node->h_obj = PyFloat_FromDouble(node->h)) == NULL)
        return -1;
    if (parse_pulls(node, pulls) < 0)
        return -1;
    if (parse_batches(sets, &node->sets, &node->nsets) < 0)
        return -1;
    return parse_batches(gets, &node->gets, &node->ngets);
}

static void Loop_dealloc(Loop *self)
{
    Py_ssize_t i;
    for (i = 0; i < self->n; i++)
        free_node(&self->nodes[i]);
    PyMem_Free(self->nodes);
    PyMem_Free(self->order);
    PyMem_Free(self->slices);
    Py_XDECREF(self->watch_start);
    Py_XDECREF(self->watch_stop);
    Py_XDECREF(self->keep);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* Loop(nodes, jacobi, start, step, ticks, tail, watch_start, watch_stop, order): ``nodes``
 * (a list of node specs, see parse_node) is kept alive with everything it references;
 * ``order``: the node indices in declaration order. */
static int Loop_init(Loop *self, PyObject *args, PyObject *kwargs)
{
    PyObject *nodes, *start_cb, *stop_cb, *order;
    Py_ssize_t i, n;
    if (self->nodes != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "a Loop is made once");
        return -1;
    }
    if (!PyArg_ParseTuple(args, "O!pddLLOOO!", &PyList_Type, &nodes, &self->jacobi,
                          &self->start, &self->step, &self->ticks, &self->tail, &start_cb,
                          &stop_cb, &PyList_Type, &order))
        return -1;
    n = PyList_GET_SIZE(nodes);
    if (PyList_GET_SIZE(order) != n) {
        PyErr_SetString(PyExc_ValueError, "the order must name every node once");
        return -1;
    }
    self->nodes = PyMem_Calloc(n ? n : 1, sizeof(Node));
    self->order = PyMem_Calloc(n ? n : 1, sizeof(Py_ssize_t));
    if (self->nodes == NULL || self->order == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (i = 0; i < n; i++) {
        self->order[i] = PyLong_AsSsize_t(PyList_GET_ITEM(order, i));
        if (self->order[i] < 0 || self->order[i] >= n) {
            if (!PyErr_Occurred())
                PyErr_SetString(PyExc_ValueError, "no such node in the order");
            return -1;
        }
    }
    self->current = -1;
    Py_INCREF(nodes);
    self->keep = nodes;
    Py_INCREF(start_cb);
    self->watch_start = start_cb;
    Py_INCREF(stop_cb);
    self->watch_stop = stop_cb;
    for (i = 0; i < n; i++) {
        self->n = i + 1;
        if (parse_node(&self->nodes[i], PyList_GET_ITEM(nodes, i)) < 0)
            return -1;
    }
    return 0;
}

static PyObject *Loop_set_pulls(Loop *self, PyObject *args)
{
    Py_ssize_t index;
    PyObject *pulls;
    if (!PyArg_ParseTuple(args, "nO!", &index, &PyList_Type, &pulls))
        return NULL;
    if (index < 0 || index >= self->n) {
        PyErr_SetString(PyExc_IndexError, "no such node");
        return NULL;
    }
    if (parse_pulls(&self->nodes[index], pulls) < 0)
        return NULL;
    /* the pull specs hold the addresses only: keep the list (and its arrays' owners) */
    if (PyList_Append(self->keep, pulls) < 0)
        return NULL;
    Py_RETURN_NONE;
}

static PyObject *Loop_profile(Loop *self, PyObject *on)
{
    int truth = PyObject_IsTrue(on);
    if (truth < 0)
        return NULL;
    self->profiling = truth;
    Py_RETURN_NONE;
}

/* [(node, steps, ns in sets, ns in steps, ns in gets), ...] and the ns in run() */
static PyObject *Loop_timings(Loop *self, PyObject *unused)
{
    PyObject *nodes = PyList_New(self->n);
    Py_ssize_t i;
    if (nodes == NULL)
        return NULL;
    for (i = 0; i < self->n; i++) {
        Node *node = &self->nodes[i];
        PyObject *row = Py_BuildValue("OLLLL", node->node, node->steps, node->ns_set,
                                      node->ns_step, node->ns_get);
        if (row == NULL) {
            Py_DECREF(nodes);
            return NULL;
        }
        PyList_SET_ITEM(nodes, i, row);
    }
    return Py_BuildValue("NL", nodes, self->ns_run);
}

static PyObject *Loop_get_tick(Loop *self, void *closure)
{
    return PyLong_FromLongLong(self->tick);
}

static PyObject *Loop_get_current(Loop *self, void *closure)
{
    Py_ssize_t i = self->current;
    if (i < 0 || i >= self->n)
        Py_RETURN_NONE;
    Py_INCREF(self->nodes[i].node);
    return self->nodes[i].node;
}

static PyMethodDef Loop_methods[] = {
    {"run", (PyCFunction)Loop_run, METH_VARARGS,
     "run(tick, end) -> end: step ticks tick .. end - 1 (on an error .tick is the tick reached)"},
    {"set_pulls", (PyCFunction)Loop_set_pulls, METH_VARARGS,
     "set_pulls(index, pulls): the pulls of node index (after a detach or attach)"},
    {"refresh", (PyCFunction)Loop_refresh, METH_O,
     "refresh(time): the cold gets of the nodes stepped since they were last read"},
    {"record", (PyCFunction)Loop_record, METH_VARARGS,
     "record(row address, time): the time and the recorded slices into a row of doubles"},
    {"set_record", (PyCFunction)Loop_set_record, METH_O,
     "set_record(slices): [(address, type code, count, first column), ...]"},
    {"profile", (PyCFunction)Loop_profile, METH_O,
     "profile(on): time the sets, steps and gets of every node (wall clock)"},
    {"timings", (PyCFunction)Loop_timings, METH_NOARGS,
     "timings() -> ([(node, steps, ns sets, ns steps, ns gets), ...], ns in run)"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Loop_getset[] = {
    {"tick", (getter)Loop_get_tick, NULL, "the tick reached (being stepped on an error)", NULL},
    {"current", (getter)Loop_get_current, NULL, "the node being stepped, or None", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject LoopType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "orchestrator.engine._tickloop.Loop",
    .tp_basicsize = sizeof(Loop),
    .tp_dealloc = (destructor)Loop_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The tick loop over a system's nodes (orchestrator/engine/native.py).",
    .tp_methods = Loop_methods,
    .tp_getset = Loop_getset,
    .tp_init = (initproc)Loop_init,
    .tp_new = PyType_GenericNew,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_tickloop",
    "The master's tick loop in C (see orchestrator/engine/native.py).", -1, NULL,
};

PyMODINIT_FUNC PyInit__tickloop(void)
{
    PyObject *m;
    if (PyType_Ready(&LoopType) < 0)
        return NULL;
    s_check = PyUnicode_InternFromString("check");
    s_check_finite = PyUnicode_InternFromString("check_finite");
    s_fresh = PyUnicode_InternFromString("fresh");
    s_terminate = PyUnicode_InternFromString("terminate_requested");
    s_failed = PyUnicode_InternFromString("failed");
    s_step_error = PyUnicode_InternFromString("step_error");
    if (!s_check || !s_check_finite || !s_fresh || !s_terminate || !s_failed || !s_step_error)
        return NULL;
    m = PyModule_Create(&module);
    if (m == NULL)
        return NULL;
    /* what native.py checks: a build of an older source is not used (its specs differ) */
    if (PyModule_AddIntConstant(m, "LAYOUT", LAYOUT) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    Py_INCREF(&LoopType);
    if (PyModule_AddObject(m, "Loop", (PyObject *)&LoopType) < 0) {
        Py_DECREF(&LoopType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
