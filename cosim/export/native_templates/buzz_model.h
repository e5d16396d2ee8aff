/* buzzsim native FMU: the interface between the FMI 2.0 co-simulation layer (fmi2_slave.c)
 * and one model (rom_model.c, hinge_model.c). Generated sources; see cosim/export/native_rom.py.
 *
 * A model keeps every real variable in ModelData.r[value reference] and its whole internal
 * state (delay lines, counters, scratch) in ModelData itself, with fixed sizes, so that the
 * FMU state (fmi2GetFMUstate, fmi2SerializeFMUstate) is a plain copy of ModelData.
 */
#ifndef BUZZ_MODEL_H
#define BUZZ_MODEL_H

#include <stddef.h>

#include "model_config.h" /* generated: MODEL_IDENTIFIER, MODEL_GUID, N_REALS, ModelData,
                           * N_BOOLEANS (Boolean parameters in ModelData.b[] from value
                           * reference BOOLEAN_VR0 on) */

enum { CAUSALITY_PARAMETER = 0, CAUSALITY_INPUT = 1, CAUSALITY_OUTPUT = 2 };

/* causality of each value reference 0 .. N_REALS - 1 */
extern const int model_causality[N_REALS];

/* start values of every variable and a fresh internal state (fmi2Instantiate, fmi2Reset) */
void model_start(ModelData *m);

/* after a change of inputs or parameters: outputs that depend on them directly (and, in
 * initialization mode, the outputs the initialization will compute) */
void model_update(ModelData *m, int initializing);

/* fmi2ExitInitializationMode: check parameters, compute the outputs at the start time.
 * Returns 0, or nonzero with a message naming the bad value and what is allowed. */
int model_initialize(ModelData *m, char *message, size_t size);

/* fmi2DoStep from t over h. Returns MODEL_OK, MODEL_WARNING (the step is done; the message
 * goes to the log with fmi2Warning) or MODEL_ERROR (with a message). */
enum { MODEL_OK = 0, MODEL_ERROR = 1, MODEL_WARNING = 2 };
int model_do_step(ModelData *m, double t, double h, char *message, size_t size);

/* a ModelData from a state (fmi2SetFMUstate, fmi2DeSerializeFMUstate) that this model can be
 * in: every index in range, every flag 0 or 1, every number finite where it must be. Returns
 * 0, or nonzero with a message naming the first bad field. */
int model_check_state(const ModelData *m, char *message, size_t size);

#endif
