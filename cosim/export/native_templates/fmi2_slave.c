/* buzzsim native FMU: the FMI 2.0 co-simulation interface over one model (buzz_model.h).
 *
 * Plain C99, no dependency beyond the C library and libm. Generated sources; see
 * cosim/export/native_rom.py. Every call checks its instance and state, reports problems through the
 * importer's logger and returns fmi2Error; nothing here aborts the importing process.
 *
 * FMU state (fmi2GetFMUstate / fmi2SetFMUstate / serialization) is a copy of the whole
 * instance state: the model's variables and internal state (ModelData), the time, the mode
 * and whether the instance has failed. A serialized state starts with a header (magic, the
 * model GUID and the size of ModelData), checked when it is read back; every field of a state
 * given to fmi2SetFMUstate or read by fmi2DeSerializeFMUstate is checked before use
 * (model_check_state: ring positions, flags, finite numbers), so a corrupt state is fmi2Error.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "buzz_model.h"

#define MESSAGE_SIZE 512
#define STATE_MAGIC "buzzsim-fmu-state-1"

typedef enum { MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEP, MODE_TERMINATED } Mode;

/* what fmi2GetFMUstate copies */
typedef struct {
    ModelData data;
    double time;
    int mode;
    int failed;
} SlaveState;

typedef struct {
    SlaveState s;
    fmi2CallbackFunctions callbacks;
    char *instance_name;
    int logging_on;
} Slave;

/* header of a serialized state */
typedef struct {
    char magic[24];
    char guid[64];
    unsigned long long data_size;
} StateHeader;

static void log_message(const Slave *slave, fmi2Status status, const char *category,
                        const char *format, ...) {
    char text[MESSAGE_SIZE], escaped[2 * MESSAGE_SIZE];
    size_t i, j = 0;
    va_list args;
    if (slave == NULL || slave->callbacks.logger == NULL) return;
    if (status == fmi2OK && !slave->logging_on) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    /* the text is passed as the format (importers written in other languages, e.g. fmpy's
     * ctypes logger, cannot expand variadic arguments), so its '%' are escaped */
    for (i = 0; text[i] != '\0'; i++) {
        if (text[i] == '%') escaped[j++] = '%';
        escaped[j++] = text[i];
    }
    escaped[j] = '\0';
    slave->callbacks.logger(slave->callbacks.componentEnvironment, slave->instance_name,
                            status, category, escaped);
}

/* an error that makes the instance unusable until fmi2Reset or fmi2SetFMUstate */
static fmi2Status fail(Slave *slave, const char *call, const char *message) {
    slave->s.failed = 1;
    log_message(slave, fmi2Error, "logStatusError", "%s: %s", call, message);
    return fmi2Error;
}

/* an error in the call itself (bad arguments, wrong mode); the instance stays usable */
static fmi2Status refuse(const Slave *slave, const char *call, const char *message) {
    log_message(slave, fmi2Error, "logStatusError", "%s: %s", call, message);
    return fmi2Error;
}

static int usable(const Slave *slave, const char *call) {
    if (slave == NULL) return 0;
    if (slave->s.failed) {
        log_message(slave, fmi2Error, "logStatusError",
                    "%s: the instance failed earlier (see the previous message); call "
                    "fmi2Reset or fmi2SetFMUstate first", call);
        return 0;
    }
    return 1;
}

/* ---------------------------------------------------------------- common functions */

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[]) {
    Slave *slave = (Slave *)c;
    (void)nCategories;
    (void)categories;
    if (slave == NULL) return fmi2Error;
    slave->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    Slave *slave;
    const char *name = instanceName ? instanceName : "";
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL || functions->logger == NULL) return NULL;
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: %s is a co-simulation FMU only (fmi2CoSimulation)",
                          MODEL_IDENTIFIER);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, MODEL_GUID) != 0) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: GUID %s does not match this binary's %s: the "
                          "modelDescription.xml belongs to another build of %s",
                          fmuGUID ? fmuGUID : "(null)", MODEL_GUID, MODEL_IDENTIFIER);
        return NULL;
    }
    slave = (Slave *)calloc(1, sizeof(Slave));
    if (slave == NULL) return NULL;
    slave->instance_name = (char *)malloc(strlen(name) + 1);
    if (slave->instance_name == NULL) {
        free(slave);
        return NULL;
    }
    strcpy(slave->instance_name, name);
    slave->callbacks = *functions;
    slave->logging_on = loggingOn ? 1 : 0;
    model_start(&slave->s.data);
    slave->s.mode = MODE_INSTANTIATED;
    return slave;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) {
    Slave *slave = (Slave *)c;
    if (slave == NULL) return;
    free(slave->instance_name);
    free(slave);
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Slave *slave = (Slave *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!usable(slave, "fmi2SetupExperiment")) return fmi2Error;
    if (slave->s.mode != MODE_INSTANTIATED)
        return refuse(slave, "fmi2SetupExperiment", "only allowed after fmi2Instantiate");
    if (!isfinite(startTime))
        return refuse(slave, "fmi2SetupExperiment", "startTime must be finite");
    slave->s.time = startTime;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Slave *slave = (Slave *)c;
    if (!usable(slave, "fmi2EnterInitializationMode")) return fmi2Error;
    if (slave->s.mode != MODE_INSTANTIATED)
        return refuse(slave, "fmi2EnterInitializationMode", "only allowed after fmi2Instantiate");
    slave->s.mode = MODE_INITIALIZATION;
    model_update(&slave->s.data, 1);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Slave *slave = (Slave *)c;
    char message[MESSAGE_SIZE];
    if (!usable(slave, "fmi2ExitInitializationMode")) return fmi2Error;
    if (slave->s.mode != MODE_INITIALIZATION)
        return refuse(slave, "fmi2ExitInitializationMode", "call fmi2EnterInitializationMode first");
    if (model_initialize(&slave->s.data, message, sizeof message) != 0)
        return fail(slave, "fmi2ExitInitializationMode", message);
    slave->s.mode = MODE_STEP;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) {
    Slave *slave = (Slave *)c;
    if (slave == NULL) return fmi2Error;
    slave->s.mode = MODE_TERMINATED;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    Slave *slave = (Slave *)c;
    if (slave == NULL) return fmi2Error;
    memset(&slave->s, 0, sizeof slave->s);
    model_start(&slave->s.data);
    slave->s.mode = MODE_INSTANTIATED;
    return fmi2OK;
}

/* ---------------------------------------------------------------- variables */

static fmi2Status check_vrs(const Slave *slave, const char *call, const fmi2ValueReference vr[],
                            size_t nvr) {
    size_t i;
    if (nvr > 0 && vr == NULL) return refuse(slave, call, "vr is NULL");
    for (i = 0; i < nvr; i++) {
        if (vr[i] >= N_REALS) {
            char message[MESSAGE_SIZE];
            snprintf(message, sizeof message,
                     "value reference %u is not a Real of this FMU (0 .. %d)", vr[i],
                     N_REALS - 1);
            return refuse(slave, call, message);
        }
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   fmi2Real value[]) {
    Slave *slave = (Slave *)c;
    size_t i;
    if (slave == NULL) return fmi2Error;
    if (check_vrs(slave, "fmi2GetReal", vr, nvr) != fmi2OK) return fmi2Error;
    if (nvr > 0 && value == NULL) return refuse(slave, "fmi2GetReal", "value is NULL");
    for (i = 0; i < nvr; i++) value[i] = slave->s.data.r[vr[i]];
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[]) {
    Slave *slave = (Slave *)c;
    size_t i;
    if (!usable(slave, "fmi2SetReal")) return fmi2Error;
    if (check_vrs(slave, "fmi2SetReal", vr, nvr) != fmi2OK) return fmi2Error;
    if (nvr > 0 && value == NULL) return refuse(slave, "fmi2SetReal", "value is NULL");
    for (i = 0; i < nvr; i++) {
        int causality = model_causality[vr[i]];
        char message[MESSAGE_SIZE];
        if (causality == CAUSALITY_OUTPUT) {
            snprintf(message, sizeof message, "value reference %u is an output", vr[i]);
            return refuse(slave, "fmi2SetReal", message);
        }
        if (causality == CAUSALITY_PARAMETER && slave->s.mode == MODE_STEP) {
            snprintf(message, sizeof message,
                     "value reference %u is a fixed parameter: set it before "
                     "fmi2ExitInitializationMode", vr[i]);
            return refuse(slave, "fmi2SetReal", message);
        }
    }
    for (i = 0; i < nvr; i++) slave->s.data.r[vr[i]] = value[i];
    model_update(&slave->s.data, slave->s.mode != MODE_STEP);
    return fmi2OK;
}

static fmi2Status no_variables(fmi2Component c, const char *call, size_t nvr) {
    if (c == NULL) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    return refuse((Slave *)c, call, "this FMU has no variables of this type");
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Integer value[]) {
    (void)vr;
    (void)value;
    return no_variables(c, "fmi2GetInteger", nvr);
}

#if N_BOOLEANS > 0
/* Boolean variables are fixed parameters, value references BOOLEAN_VR0 .. + N_BOOLEANS - 1 */
static fmi2Status check_boolean_vrs(const Slave *slave, const char *call,
                                    const fmi2ValueReference vr[], size_t nvr,
                                    const void *value) {
    size_t i;
    char message[MESSAGE_SIZE];
    if (nvr > 0 && (vr == NULL || value == NULL)) return refuse(slave, call, "vr or value is NULL");
    for (i = 0; i < nvr; i++) {
        if (vr[i] < BOOLEAN_VR0 || vr[i] >= BOOLEAN_VR0 + N_BOOLEANS) {
            snprintf(message, sizeof message,
                     "value reference %u is not a Boolean of this FMU (%d .. %d)", vr[i],
                     BOOLEAN_VR0, BOOLEAN_VR0 + N_BOOLEANS - 1);
            return refuse(slave, call, message);
        }
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Boolean value[]) {
    Slave *slave = (Slave *)c;
    size_t i;
    if (slave == NULL) return fmi2Error;
    if (check_boolean_vrs(slave, "fmi2GetBoolean", vr, nvr, value) != fmi2OK) return fmi2Error;
    for (i = 0; i < nvr; i++) value[i] = slave->s.data.b[vr[i] - BOOLEAN_VR0] ? fmi2True : fmi2False;
    return fmi2OK;
}
#else
FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Boolean value[]) {
    (void)vr;
    (void)value;
    return no_variables(c, "fmi2GetBoolean", nvr);
}
#endif

FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2String value[]) {
    (void)vr;
    (void)value;
    return no_variables(c, "fmi2GetString", nvr);
}

FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Integer value[]) {
    (void)vr;
    (void)value;
    return no_variables(c, "fmi2SetInteger", nvr);
}

#if N_BOOLEANS > 0
FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Boolean value[]) {
    Slave *slave = (Slave *)c;
    size_t i;
    if (!usable(slave, "fmi2SetBoolean")) return fmi2Error;
    if (check_boolean_vrs(slave, "fmi2SetBoolean", vr, nvr, value) != fmi2OK) return fmi2Error;
    if (nvr > 0 && slave->s.mode == MODE_STEP)
        return refuse(slave, "fmi2SetBoolean",
                      "Boolean variables are fixed parameters: set them before "
                      "fmi2ExitInitializationMode");
    for (i = 0; i < nvr; i++) slave->s.data.b[vr[i] - BOOLEAN_VR0] = value[i] ? 1 : 0;
    return fmi2OK;
}
#else
FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Boolean value[]) {
    (void)vr;
    (void)value;
    return no_variables(c, "fmi2SetBoolean", nvr);
}
#endif

FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[]) {
    (void)vr;
    (void)value;
    return no_variables(c, "fmi2SetString", nvr);
}

/* ---------------------------------------------------------------- FMU state */

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Slave *slave = (Slave *)c;
    SlaveState *copy;
    if (slave == NULL) return fmi2Error;
    if (FMUstate == NULL) return refuse(slave, "fmi2GetFMUstate", "FMUstate is NULL");
    copy = (SlaveState *)(*FMUstate != NULL ? *FMUstate : malloc(sizeof(SlaveState)));
    if (copy == NULL) return fail(slave, "fmi2GetFMUstate", "out of memory");
    *copy = slave->s;
    *FMUstate = copy;
    return fmi2OK;
}

/* every field of a state must be one this FMU can be in before it is used (a state comes
 * from the host's memory or from bytes) */
static fmi2Status check_state(const Slave *slave, const char *call, const SlaveState *state) {
    char message[MESSAGE_SIZE], detail[MESSAGE_SIZE];
    if (state->mode < MODE_INSTANTIATED || state->mode > MODE_TERMINATED)
        snprintf(detail, sizeof detail, "mode %d is not one of 0 .. %d", state->mode,
                 MODE_TERMINATED);
    else if (state->failed != 0 && state->failed != 1)
        snprintf(detail, sizeof detail, "failed flag %d is not 0 or 1", state->failed);
    else if (!isfinite(state->time))
        snprintf(detail, sizeof detail, "time %g s is not finite", state->time);
    else if (model_check_state(&state->data, detail, sizeof detail) != 0)
        ;
    else
        return fmi2OK;
    snprintf(message, sizeof message, "not a state of this FMU (%s): refused", detail);
    return refuse(slave, call, message);
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Slave *slave = (Slave *)c;
    if (slave == NULL) return fmi2Error;
    if (FMUstate == NULL) return refuse(slave, "fmi2SetFMUstate", "FMUstate is NULL");
    if (check_state(slave, "fmi2SetFMUstate", (const SlaveState *)FMUstate) != fmi2OK)
        return fmi2Error;
    slave->s = *(const SlaveState *)FMUstate;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    if (c == NULL) return fmi2Error;
    if (FMUstate != NULL) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                  size_t *size) {
    (void)FMUstate;
    if (c == NULL || size == NULL) return fmi2Error;
    *size = sizeof(StateHeader) + sizeof(SlaveState);
    return fmi2OK;
}

static void state_header(StateHeader *header) {
    memset(header, 0, sizeof *header);
    strncpy(header->magic, STATE_MAGIC, sizeof header->magic - 1);
    strncpy(header->guid, MODEL_GUID, sizeof header->guid - 1);
    header->data_size = (unsigned long long)sizeof(SlaveState);
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                             fmi2Byte serializedState[], size_t size) {
    Slave *slave = (Slave *)c;
    StateHeader header;
    if (slave == NULL) return fmi2Error;
    if (FMUstate == NULL || serializedState == NULL)
        return refuse(slave, "fmi2SerializeFMUstate", "FMUstate or serializedState is NULL");
    if (size < sizeof header + sizeof(SlaveState))
        return refuse(slave, "fmi2SerializeFMUstate",
                      "buffer too small: ask fmi2SerializedFMUstateSize");
    state_header(&header);
    memcpy(serializedState, &header, sizeof header);
    memcpy(serializedState + sizeof header, FMUstate, sizeof(SlaveState));
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                               size_t size, fmi2FMUstate *FMUstate) {
    Slave *slave = (Slave *)c;
    StateHeader expected, header;
    SlaveState *copy;
    if (slave == NULL) return fmi2Error;
    if (serializedState == NULL || FMUstate == NULL)
        return refuse(slave, "fmi2DeSerializeFMUstate", "serializedState or FMUstate is NULL");
    state_header(&expected);
    if (size != sizeof header + sizeof(SlaveState))
        return refuse(slave, "fmi2DeSerializeFMUstate",
                      "size does not match a state of this FMU");
    memcpy(&header, serializedState, sizeof header);
    if (memcmp(&header, &expected, sizeof header) != 0)
        return refuse(slave, "fmi2DeSerializeFMUstate",
                      "the bytes are not a state of this FMU build (magic, GUID or size differ)");
    {
        SlaveState read;
        memcpy(&read, serializedState + sizeof header, sizeof(SlaveState));
        if (check_state(slave, "fmi2DeSerializeFMUstate", &read) != fmi2OK) return fmi2Error;
        copy = (SlaveState *)(*FMUstate != NULL ? *FMUstate : malloc(sizeof(SlaveState)));
        if (copy == NULL) return fail(slave, "fmi2DeSerializeFMUstate", "out of memory");
        *copy = read;
    }
    *FMUstate = copy;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[],
                                                    fmi2Real dvUnknown[]) {
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    if (c == NULL) return fmi2Error;
    return refuse((Slave *)c, "fmi2GetDirectionalDerivative", "not provided by this FMU");
}

/* ---------------------------------------------------------------- co-simulation */

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   const fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (c == NULL) return fmi2Error;
    return refuse((Slave *)c, "fmi2SetRealInputDerivatives",
                  "inputs are held over the step (canInterpolateInputs=false)");
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (c == NULL) return fmi2Error;
    return refuse((Slave *)c, "fmi2GetRealOutputDerivatives",
                  "not provided (maxOutputDerivativeOrder=0)");
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Slave *slave = (Slave *)c;
    char message[MESSAGE_SIZE];
    int result;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!usable(slave, "fmi2DoStep")) return fmi2Error;
    if (slave->s.mode != MODE_STEP)
        return refuse(slave, "fmi2DoStep", "call fmi2ExitInitializationMode first");
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize)) {
        snprintf(message, sizeof message, "communication step %.17g s must be > 0",
                 communicationStepSize);
        return refuse(slave, "fmi2DoStep", message);
    }
    result = model_do_step(&slave->s.data, currentCommunicationPoint, communicationStepSize,
                           message, sizeof message);
    if (result == MODEL_ERROR) {
        char where[MESSAGE_SIZE];
        snprintf(where, sizeof where, "fmi2DoStep at t=%.9g s, h=%.9g s",
                 currentCommunicationPoint, communicationStepSize);
        return fail(slave, where, message);
    }
    slave->s.time = currentCommunicationPoint + communicationStepSize;
    if (result == MODEL_WARNING) {
        log_message(slave, fmi2Warning, "logStatusWarning", "%s", message);
        return fmi2Warning;
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    return refuse((Slave *)c, "fmi2CancelStep", "fmi2DoStep is synchronous");
}

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s;
    if (c == NULL || value == NULL) return fmi2Error;
    *value = ((Slave *)c)->s.failed ? fmi2Error : fmi2OK;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                         fmi2Real *value) {
    Slave *slave = (Slave *)c;
    if (slave == NULL || value == NULL) return fmi2Error;
    if (s != fmi2LastSuccessfulTime)
        return refuse(slave, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is provided");
    *value = slave->s.time;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer *value) {
    (void)s;
    (void)value;
    if (c == NULL) return fmi2Error;
    return refuse((Slave *)c, "fmi2GetIntegerStatus", "no integer status is provided");
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean *value) {
    if (c == NULL || value == NULL) return fmi2Error;
    if (s != fmi2Terminated)
        return refuse((Slave *)c, "fmi2GetBooleanStatus", "only fmi2Terminated is provided");
    *value = fmi2False;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String *value) {
    (void)s;
    (void)value;
    if (c == NULL) return fmi2Error;
    return refuse((Slave *)c, "fmi2GetStringStatus", "no string status is provided");
}
