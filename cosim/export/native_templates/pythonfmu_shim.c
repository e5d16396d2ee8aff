/* buzzsim pythonfmu FMUs: an FMI 2.0 layer in front of pythonfmu's library that keeps the
 * FMI statuses strict. Generated sources; see cosim/export/pythonfmu_shim.py.
 *
 * pythonfmu 0.7 can answer only fmi2OK, fmi2Discard (do_step returned False) and fmi2Fatal
 * (any Python exception, after which it has freed its Python instance: a later fmi2Terminate
 * or fmi2FreeInstance crashes the host). It logs nothing unless logging is on, errors
 * included. This library is the FMU's binary (binaries/linux64/<modelIdentifier>.so); it
 * loads pythonfmu's (SHIM_INNER_LIBRARY, beside it) and forwards every call, and:
 *
 *  - a value reference that is not a variable of the called type is refused with fmi2Error
 *    and a message naming it, before pythonfmu sees it (the instance stays usable);
 *  - a communication step that is not finite and > 0 is refused with fmi2Error;
 *  - a call returns the worst status the slave logged during it (the slaves log the reason of
 *    every failure with fmi2Error and of a warning with fmi2Warning), so a failed step or
 *    initialization is fmi2Error with its message, not fmi2Discard or fmi2OK;
 *  - pythonfmu's fmi2Fatal becomes fmi2Error; the instance is then marked failed: every later
 *    call but fmi2Terminate / fmi2FreeInstance is refused, and those two no longer reach
 *    pythonfmu (its instance is gone), so the host can still clean up;
 *  - the GUID is checked at fmi2Instantiate; pythonfmu always runs with logging on and this
 *    layer forwards warnings and errors always, other messages when the host asked for them.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "shim_config.h" /* generated: SHIM_GUID, SHIM_INNER_LIBRARY, SHIM_TYPES, SHIM_N_VARS */

#define MESSAGE_SIZE 1024

enum { TYPE_REAL = 0, TYPE_INTEGER = 1, TYPE_BOOLEAN = 2, TYPE_STRING = 3 };
static const char *const TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String"};

/* pythonfmu's functions, loaded once per process */
static struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2GetBooleanTYPE *get_boolean;
    fmi2GetStringTYPE *get_string;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetBooleanTYPE *set_boolean;
    fmi2SetStringTYPE *set_string;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *state_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2DoStepTYPE *do_step;
    fmi2GetStatusTYPE *get_status;
    fmi2GetRealStatusTYPE *get_real_status;
    fmi2GetIntegerStatusTYPE *get_integer_status;
    fmi2GetBooleanStatusTYPE *get_boolean_status;
    fmi2GetStringStatusTYPE *get_string_status;
} inner;
static void *inner_library = NULL;

typedef struct {
    fmi2Component component;          /* pythonfmu's instance */
    fmi2CallbackFunctions host;       /* the importer's callbacks */
    fmi2CallbackFunctions forwarded;  /* given to pythonfmu: its logger is shim_logger */
    char *name;
    int logging_on;                   /* the importer's debug logging */
    fmi2Status worst;                 /* worst status logged during the current call */
    int failed;                       /* pythonfmu answered fmi2Fatal: its instance is gone */
} Shim;

static void emit(const Shim *shim, fmi2Status status, const char *category, const char *text) {
    char escaped[2 * MESSAGE_SIZE];
    size_t i, j = 0;
    /* the text goes out as the format: escape its '%' (importers such as fmpy's ctypes logger
     * cannot expand variadic arguments) */
    for (i = 0; text[i] != '\0' && j < sizeof escaped - 2; i++) {
        if (text[i] == '%') escaped[j++] = '%';
        escaped[j++] = text[i];
    }
    escaped[j] = '\0';
    shim->host.logger(shim->host.componentEnvironment, shim->name, status,
                      category ? category : "logAll", escaped);
}

static void shim_error(Shim *shim, const char *call, const char *message) {
    char text[MESSAGE_SIZE];
    snprintf(text, sizeof text, "%s: %s", call, message);
    emit(shim, fmi2Error, "logStatusError", text);
}

/* pythonfmu's logger calls: the message is the whole text (pythonfmu passes no arguments) */
static void shim_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    Shim *shim = (Shim *)env;
    (void)name;
    if (shim == NULL || message == NULL) return;
    if (status > shim->worst) shim->worst = status;
    if (status >= fmi2Warning || shim->logging_on) emit(shim, status, category, message);
}

static int load_inner(const fmi2CallbackFunctions *functions, const char *name) {
    Dl_info info;
    char path[4096];
    const char *slash;
    if (inner_library != NULL) return 1;
    if (dladdr((void *)&load_inner, &info) == 0 || info.dli_fname == NULL) return 0;
    slash = strrchr(info.dli_fname, '/');
    snprintf(path, sizeof path, "%.*s/%s", slash ? (int)(slash - info.dli_fname) : 1,
             slash ? info.dli_fname : ".", SHIM_INNER_LIBRARY);
    inner_library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (inner_library == NULL) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: cannot load pythonfmu's library beside this one: %s",
                          dlerror());
        return 0;
    }
#define LOAD(field, symbol) *(void **)&inner.field = dlsym(inner_library, symbol)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(set_debug_logging, "fmi2SetDebugLogging");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_init, "fmi2EnterInitializationMode");
    LOAD(exit_init, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(reset, "fmi2Reset");
    LOAD(get_real, "fmi2GetReal");
    LOAD(get_integer, "fmi2GetInteger");
    LOAD(get_boolean, "fmi2GetBoolean");
    LOAD(get_string, "fmi2GetString");
    LOAD(set_real, "fmi2SetReal");
    LOAD(set_integer, "fmi2SetInteger");
    LOAD(set_boolean, "fmi2SetBoolean");
    LOAD(set_string, "fmi2SetString");
    LOAD(get_state, "fmi2GetFMUstate");
    LOAD(set_state, "fmi2SetFMUstate");
    LOAD(free_state, "fmi2FreeFMUstate");
    LOAD(state_size, "fmi2SerializedFMUstateSize");
    LOAD(serialize, "fmi2SerializeFMUstate");
    LOAD(deserialize, "fmi2DeSerializeFMUstate");
    LOAD(do_step, "fmi2DoStep");
    LOAD(get_status, "fmi2GetStatus");
    LOAD(get_real_status, "fmi2GetRealStatus");
    LOAD(get_integer_status, "fmi2GetIntegerStatus");
    LOAD(get_boolean_status, "fmi2GetBooleanStatus");
    LOAD(get_string_status, "fmi2GetStringStatus");
#undef LOAD
    if (inner.instantiate == NULL || inner.do_step == NULL || inner.free_instance == NULL) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: %s is not pythonfmu's FMI 2.0 library",
                          SHIM_INNER_LIBRARY);
        return 0;
    }
    return 1;
}

/* a call on a usable instance: NULL (and the caller returns fmi2Error) otherwise */
static Shim *begin(fmi2Component c, const char *call) {
    Shim *shim = (Shim *)c;
    if (shim == NULL) return NULL;
    if (shim->failed) {
        shim_error(shim, call, "the instance failed earlier (see the previous messages); only "
                               "fmi2Terminate and fmi2FreeInstance are possible");
        return NULL;
    }
    shim->worst = fmi2OK;
    return shim;
}

/* the status of a forwarded call: pythonfmu's, raised to the worst status logged */
static fmi2Status finish(Shim *shim, const char *call, fmi2Status status) {
    if (status == fmi2Fatal || shim->worst == fmi2Fatal) {
        shim->failed = 1;
        shim_error(shim, call, "the Python slave raised (pythonfmu fmi2Fatal); the instance "
                               "is unusable, free it");
        return fmi2Error;
    }
    if (shim->worst > status) status = shim->worst;
    return status;
}

static fmi2Status check_vrs(Shim *shim, const char *call, const fmi2ValueReference vr[],
                            size_t nvr, int type) {
    size_t i;
    char message[MESSAGE_SIZE];
    if (nvr > 0 && vr == NULL) {
        shim_error(shim, call, "vr is NULL");
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        if (vr[i] >= SHIM_N_VARS || SHIM_TYPES[vr[i]] != type) {
            snprintf(message, sizeof message,
                     "value reference %u is not a %s variable of this FMU (%s)", vr[i],
                     TYPE_NAMES[type], SHIM_VARIABLES_TEXT);
            shim_error(shim, call, message);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------- common functions */

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    Shim *shim;
    const char *name = instanceName ? instanceName : "";
    if (functions == NULL || functions->logger == NULL) return NULL;
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: this is a co-simulation FMU only (fmi2CoSimulation)");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, SHIM_GUID) != 0) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: GUID %s does not match this binary's %s: the "
                          "modelDescription.xml belongs to another build",
                          fmuGUID ? fmuGUID : "(null)", SHIM_GUID);
        return NULL;
    }
    if (fmuResourceLocation == NULL) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: fmuResourceLocation is NULL: give the URI of the "
                          "FMU's resources folder");
        return NULL;
    }
    if (!load_inner(functions, name)) return NULL;
    shim = (Shim *)calloc(1, sizeof(Shim));
    if (shim == NULL) return NULL;
    shim->name = (char *)malloc(strlen(name) + 1);
    if (shim->name == NULL) {
        free(shim);
        return NULL;
    }
    strcpy(shim->name, name);
    shim->host = *functions;
    shim->forwarded = *functions;
    shim->forwarded.logger = shim_logger;
    shim->forwarded.componentEnvironment = shim;
    shim->logging_on = loggingOn ? 1 : 0;
    shim->component = inner.instantiate(name, fmuType, fmuGUID, fmuResourceLocation,
                                        &shim->forwarded, visible, fmi2True);
    if (shim->component == NULL) {
        free(shim->name);
        free(shim);
        return NULL;
    }
    return shim;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) {
    Shim *shim = (Shim *)c;
    if (shim == NULL) return;
    if (!shim->failed) inner.free_instance(shim->component);
    free(shim->name);
    free(shim);
}

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[]) {
    Shim *shim = (Shim *)c;
    (void)nCategories;
    (void)categories;
    if (shim == NULL) return fmi2Error;
    shim->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Shim *shim = begin(c, "fmi2SetupExperiment");
    if (shim == NULL) return fmi2Error;
    if (!isfinite(startTime)) {
        shim_error(shim, "fmi2SetupExperiment", "startTime must be finite");
        return fmi2Error;
    }
    return finish(shim, "fmi2SetupExperiment",
                  inner.setup_experiment(shim->component, toleranceDefined, tolerance, startTime,
                                         stopTimeDefined, stopTime));
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Shim *shim = begin(c, "fmi2EnterInitializationMode");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2EnterInitializationMode", inner.enter_init(shim->component));
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Shim *shim = begin(c, "fmi2ExitInitializationMode");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2ExitInitializationMode", inner.exit_init(shim->component));
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) {
    Shim *shim = (Shim *)c;
    if (shim == NULL) return fmi2Error;
    if (shim->failed) return fmi2OK; /* nothing left to terminate */
    shim->worst = fmi2OK;
    return finish(shim, "fmi2Terminate", inner.terminate(shim->component));
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    Shim *shim = begin(c, "fmi2Reset");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2Reset", inner.reset(shim->component));
}

/* ---------------------------------------------------------------- variables */

#define FORWARD_VARIABLES(function, call, field, type, value_type)                           \
    FMI2_Export fmi2Status function(fmi2Component c, const fmi2ValueReference vr[],          \
                                    size_t nvr, value_type value) {                          \
        Shim *shim = begin(c, call);                                                         \
        if (shim == NULL) return fmi2Error;                                                  \
        if (check_vrs(shim, call, vr, nvr, type) != fmi2OK) return fmi2Error;                \
        if (nvr > 0 && value == NULL) {                                                      \
            shim_error(shim, call, "value is NULL");                                         \
            return fmi2Error;                                                                \
        }                                                                                    \
        if (nvr == 0) return fmi2OK;                                                         \
        return finish(shim, call, inner.field(shim->component, vr, nvr, value));             \
    }

FORWARD_VARIABLES(fmi2GetReal, "fmi2GetReal", get_real, TYPE_REAL, fmi2Real *)
FORWARD_VARIABLES(fmi2GetInteger, "fmi2GetInteger", get_integer, TYPE_INTEGER, fmi2Integer *)
FORWARD_VARIABLES(fmi2GetBoolean, "fmi2GetBoolean", get_boolean, TYPE_BOOLEAN, fmi2Boolean *)
FORWARD_VARIABLES(fmi2GetString, "fmi2GetString", get_string, TYPE_STRING, fmi2String *)
FORWARD_VARIABLES(fmi2SetReal, "fmi2SetReal", set_real, TYPE_REAL, const fmi2Real *)
FORWARD_VARIABLES(fmi2SetInteger, "fmi2SetInteger", set_integer, TYPE_INTEGER,
                  const fmi2Integer *)
FORWARD_VARIABLES(fmi2SetBoolean, "fmi2SetBoolean", set_boolean, TYPE_BOOLEAN,
                  const fmi2Boolean *)
FORWARD_VARIABLES(fmi2SetString, "fmi2SetString", set_string, TYPE_STRING, const fmi2String *)

/* ---------------------------------------------------------------- FMU state */

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Shim *shim = begin(c, "fmi2GetFMUstate");
    if (shim == NULL) return fmi2Error;
    if (FMUstate == NULL) {
        shim_error(shim, "fmi2GetFMUstate", "FMUstate is NULL");
        return fmi2Error;
    }
    return finish(shim, "fmi2GetFMUstate", inner.get_state(shim->component, FMUstate));
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Shim *shim = begin(c, "fmi2SetFMUstate");
    if (shim == NULL) return fmi2Error;
    if (FMUstate == NULL) {
        shim_error(shim, "fmi2SetFMUstate", "FMUstate is NULL");
        return fmi2Error;
    }
    return finish(shim, "fmi2SetFMUstate", inner.set_state(shim->component, FMUstate));
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Shim *shim = begin(c, "fmi2FreeFMUstate");
    if (shim == NULL) return fmi2Error;
    if (FMUstate == NULL || *FMUstate == NULL) return fmi2OK;
    return finish(shim, "fmi2FreeFMUstate", inner.free_state(shim->component, FMUstate));
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                  size_t *size) {
    Shim *shim = begin(c, "fmi2SerializedFMUstateSize");
    if (shim == NULL) return fmi2Error;
    if (FMUstate == NULL || size == NULL) {
        shim_error(shim, "fmi2SerializedFMUstateSize", "FMUstate or size is NULL");
        return fmi2Error;
    }
    return finish(shim, "fmi2SerializedFMUstateSize",
                  inner.state_size(shim->component, FMUstate, size));
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                             fmi2Byte serializedState[], size_t size) {
    Shim *shim = begin(c, "fmi2SerializeFMUstate");
    if (shim == NULL) return fmi2Error;
    if (FMUstate == NULL || serializedState == NULL) {
        shim_error(shim, "fmi2SerializeFMUstate", "FMUstate or serializedState is NULL");
        return fmi2Error;
    }
    return finish(shim, "fmi2SerializeFMUstate",
                  inner.serialize(shim->component, FMUstate, serializedState, size));
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                               size_t size, fmi2FMUstate *FMUstate) {
    Shim *shim = begin(c, "fmi2DeSerializeFMUstate");
    if (shim == NULL) return fmi2Error;
    if (serializedState == NULL || FMUstate == NULL) {
        shim_error(shim, "fmi2DeSerializeFMUstate", "serializedState or FMUstate is NULL");
        return fmi2Error;
    }
    return finish(shim, "fmi2DeSerializeFMUstate",
                  inner.deserialize(shim->component, serializedState, size, FMUstate));
}

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[],
                                                    fmi2Real dvUnknown[]) {
    Shim *shim = (Shim *)c;
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    if (shim == NULL) return fmi2Error;
    shim_error(shim, "fmi2GetDirectionalDerivative", "not provided by this FMU");
    return fmi2Error;
}

/* ---------------------------------------------------------------- co-simulation */

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   const fmi2Real value[]) {
    Shim *shim = (Shim *)c;
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (shim == NULL) return fmi2Error;
    shim_error(shim, "fmi2SetRealInputDerivatives",
               "inputs are held over the step (canInterpolateInputs=false)");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[]) {
    Shim *shim = (Shim *)c;
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (shim == NULL) return fmi2Error;
    shim_error(shim, "fmi2GetRealOutputDerivatives", "not provided (maxOutputDerivativeOrder=0)");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char message[MESSAGE_SIZE];
    Shim *shim = begin(c, "fmi2DoStep");
    if (shim == NULL) return fmi2Error;
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize) ||
        !isfinite(currentCommunicationPoint)) {
        snprintf(message, sizeof message,
                 "communication step h=%.17g s from t=%.17g s: need a finite t and h > 0",
                 communicationStepSize, currentCommunicationPoint);
        shim_error(shim, "fmi2DoStep", message);
        return fmi2Error;
    }
    return finish(shim, "fmi2DoStep",
                  inner.do_step(shim->component, currentCommunicationPoint,
                                communicationStepSize, noSetFMUStatePriorToCurrentPoint));
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) {
    Shim *shim = (Shim *)c;
    if (shim == NULL) return fmi2Error;
    shim_error(shim, "fmi2CancelStep", "fmi2DoStep is synchronous");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    Shim *shim = begin(c, "fmi2GetStatus");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2GetStatus", inner.get_status(shim->component, s, value));
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                         fmi2Real *value) {
    Shim *shim = begin(c, "fmi2GetRealStatus");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2GetRealStatus", inner.get_real_status(shim->component, s, value));
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer *value) {
    Shim *shim = begin(c, "fmi2GetIntegerStatus");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2GetIntegerStatus",
                  inner.get_integer_status(shim->component, s, value));
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean *value) {
    Shim *shim = begin(c, "fmi2GetBooleanStatus");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2GetBooleanStatus",
                  inner.get_boolean_status(shim->component, s, value));
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String *value) {
    Shim *shim = begin(c, "fmi2GetStringStatus");
    if (shim == NULL) return fmi2Error;
    return finish(shim, "fmi2GetStringStatus",
                  inner.get_string_status(shim->component, s, value));
}
