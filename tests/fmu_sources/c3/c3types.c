/* A small FMI 3.0 co-simulation FMU in plain C (not made with pythonfmu) with a variable of
 * most FMI 3.0 types: an integrator x' = gain u (held while enable is false) and outputs of
 * every width derived from it and the step count. Value references:
 *   0 time (independent)   1 u Float64 in   2 u32 Float32 in   3 n16 Int16 in
 *   4 enable Boolean in    5 gain Float64 parameter (tunable)  6 label String parameter
 *   7 x Float64 out        8 y32 Float32 out = (float) x + u32
 *   9 steps UInt16 out     10 tick8 Int8 out = steps % 100 - 50
 *   11 big Int64 out = steps * 10^10 + n16   12 ubig UInt64 out = 3 steps + 2^40
 *   13 positive Boolean out = x > 0.5        14 label_length Int32 out = strlen(label)
 *   15 blob Binary out (2 bytes "qt": the master refuses Binary variables) */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

typedef struct {
    double time, u, gain, x;
    float u32;
    int16_t n16;
    bool enable;
    uint16_t steps;
    char label[256];
    fmi3LogMessageCallback log;
    fmi3InstanceEnvironment env;
} Instance;

#define I ((Instance *)instance)
#define BAD(text)                                                                 \
    do {                                                                          \
        if (I->log) I->log(I->env, fmi3Error, "logStatusError", text);            \
        return fmi3Error;                                                         \
    } while (0)

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
    fmi3Boolean logging, fmi3Boolean eventMode, fmi3Boolean earlyReturn,
    const fmi3ValueReference required[], size_t nRequired, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    if (strcmp(token, "{8c4e810f-3df3-4a00-8276-176fa3c9f003}") != 0) return NULL;
    Instance *c = calloc(1, sizeof(Instance));
    if (!c) return NULL;
    c->gain = 2.0;
    c->enable = true;
    strcpy(c->label, "abc");
    c->log = log;
    c->env = env;
    return c;
}
void fmi3FreeInstance(fmi3Instance instance) { free(instance); }
fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n,
                               const fmi3String categories[]) { return fmi3OK; }
fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    I->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) { return fmi3OK; }
/* QTT_HANG (tests/helpers/master_fmus.py builds C3Hang* with it): a native hang that Python
   cannot interrupt: 1 in fmi3Terminate, 2 in fmi3DoStep from t = 0.005 s on */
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
fmi3Status fmi3Terminate(fmi3Instance instance) {
#if defined(QTT_HANG) && QTT_HANG == 1
    hang();
#endif
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
#if defined(QTT_HANG) && QTT_HANG == 2
    if (t >= 0.005 - 1e-12) hang();
#endif
    if (I->enable) I->x += I->gain * I->u * h;
    I->steps += 1;
    I->time = t + h;
    *eventHandlingNeeded = false;
    *terminateSimulation = false;
    *earlyReturn = false;
    *lastSuccessfulTime = I->time;
    return fmi3OK;
}

/* the getters and setters: one value per value reference (no arrays) */
#define EACH for (size_t i = 0; i < nvr; i++)
#define GETTER(Type, ctype, body)                                                     \
    fmi3Status fmi3Get##Type(fmi3Instance instance, const fmi3ValueReference vr[],    \
                             size_t nvr, ctype values[], size_t nValues) {            \
        if (nValues != nvr) BAD("arrays are not supported");                          \
        EACH switch (vr[i]) { body default: BAD("no such variable of this type"); }   \
        return fmi3OK;                                                                \
    }
#define SETTER(Type, ctype, body)                                                     \
    fmi3Status fmi3Set##Type(fmi3Instance instance, const fmi3ValueReference vr[],    \
                             size_t nvr, const ctype values[], size_t nValues) {      \
        if (nValues != nvr) BAD("arrays are not supported");                          \
        EACH switch (vr[i]) { body default: BAD("not a settable variable of this type"); } \
        return fmi3OK;                                                                \
    }
#define NONE(Type, ctype) GETTER(Type, ctype, ) SETTER(Type, ctype, )

GETTER(Float64, fmi3Float64,
       case 0: values[i] = I->time; break;
       case 1: values[i] = I->u; break;
       case 5: values[i] = I->gain; break;
       case 7: values[i] = I->x; break;)
SETTER(Float64, fmi3Float64,
       case 1: I->u = values[i]; break;
       case 5: I->gain = values[i]; break;)
GETTER(Float32, fmi3Float32,
       case 2: values[i] = I->u32; break;
       case 8: values[i] = (float)I->x + I->u32; break;)
SETTER(Float32, fmi3Float32, case 2: I->u32 = values[i]; break;)
GETTER(Int16, fmi3Int16, case 3: values[i] = I->n16; break;)
SETTER(Int16, fmi3Int16, case 3: I->n16 = values[i]; break;)
GETTER(UInt16, fmi3UInt16, case 9: values[i] = I->steps; break;)
SETTER(UInt16, fmi3UInt16, )
GETTER(Int8, fmi3Int8, case 10: values[i] = (int8_t)(I->steps % 100 - 50); break;)
SETTER(Int8, fmi3Int8, )
GETTER(Int64, fmi3Int64, case 11: values[i] = (int64_t)I->steps * 10000000000LL + I->n16; break;)
SETTER(Int64, fmi3Int64, )
GETTER(UInt64, fmi3UInt64, case 12: values[i] = 3u * I->steps + (1ull << 40); break;)
SETTER(UInt64, fmi3UInt64, )
GETTER(Boolean, fmi3Boolean,
       case 4: values[i] = I->enable; break;
       case 13: values[i] = I->x > 0.5; break;)
SETTER(Boolean, fmi3Boolean, case 4: I->enable = values[i]; break;)
GETTER(Int32, fmi3Int32, case 14: values[i] = (int32_t)strlen(I->label); break;)
SETTER(Int32, fmi3Int32, )
GETTER(String, fmi3String, case 6: values[i] = I->label; break;)
SETTER(String, fmi3String,
       case 6: strncpy(I->label, values[i], sizeof I->label - 1); break;)
NONE(UInt8, fmi3UInt8)
NONE(UInt32, fmi3UInt32)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t sizes[], fmi3Binary values[], size_t nValues) {
    static const fmi3Byte blob[] = {'q', 't'};
    EACH {
        if (vr[i] != 15) BAD("no such Binary variable");
        values[i] = blob;
        sizes[i] = sizeof blob;
    }
    return fmi3OK;
}
