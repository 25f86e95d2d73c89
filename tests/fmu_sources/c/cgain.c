/* A tiny FMI 2.0 co-simulation FMU in plain C (not made with pythonfmu): y = k * u, and
 * t_out = the time at the end of the last step. Value references: k 0, u 1, y 2, t_out 3. */
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

typedef struct {
    fmi2Real r[4];
    fmi2Real time;
} Instance;

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String location, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging) {
    Instance *c = calloc(1, sizeof(Instance));
    if (type != fmi2CoSimulation || !c) return NULL;
    c->r[0] = 1.0;
    return c;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String x[]) {
    return fmi2OK;
}
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol, fmi2Real tolerance,
                               fmi2Real start, fmi2Boolean stopDefined, fmi2Real stop) {
    ((Instance *)c)->time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
/* QTT_HANG (tests/helpers/master_fmus.py builds CHang* with it): a native hang that Python
   cannot interrupt: 1 in fmi2Terminate, 2 in fmi2DoStep from t = 0.005 s on */
#if defined(QTT_HANG)
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
/* the file $QTT_HANG_MARKER (if set) is created as the hang begins: what a test waits for */
static void hang(void) {
    const char *marker = getenv("QTT_HANG_MARKER");
    if (marker) { FILE *f = fopen(marker, "w"); if (f) fclose(f); }
    for (;;) sleep(1);
}
#endif
fmi2Status fmi2Terminate(fmi2Component c) {
#if defined(QTT_HANG) && QTT_HANG == 1
    hang();
#endif
    return fmi2OK;
}
fmi2Status fmi2Reset(fmi2Component c) { return fmi2OK; }

static void update(Instance *c) { c->r[2] = c->r[0] * c->r[1]; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Instance *s = c;
    update(s);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] > 3) return fmi2Error;
        v[i] = s->r[vr[i]];
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[]) {
    Instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] > 1) return fmi2Error;
        s->r[vr[i]] = v[i];
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Instance *s = c;
#if defined(QTT_HANG) && QTT_HANG == 2
    if (t >= 0.005 - 1e-12) hang();
#endif
    s->time = t + h;
    s->r[3] = s->time;
    update(s);
    return fmi2OK;
}

/* everything else: not supported */
#define NOPE return fmi2Error;
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[]) { NOPE }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean v[]) { NOPE }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         fmi2String v[]) { NOPE }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[]) { NOPE }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[]) { NOPE }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[]) { NOPE }
#include "unsupported.h"
