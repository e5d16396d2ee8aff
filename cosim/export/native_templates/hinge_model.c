/* buzzsim native FMU: rigid-aileron hinge dynamics, Zahn & Breitsamter 2020, eq. 4:
 *
 *     I_H delta'' + k delta = M_H,   M_H = C_MH q_inf c_ref^2   (per m of span)
 *
 * integrated exactly over a step h for the moment held over the step (the zero-order hold of
 * the input); a port of cosim/coupling/hinge_dynamics.py (hinge_step) with the same operations. With
 * w^2 = k / I_H, S = sin(w h) / w, C = 2 sin^2(w h / 2) / w^2 (series for w h < 1e-6):
 *     delta(h)  = delta_0 cos(w h) + delta'_0 S + (M / I_H) C
 *     delta'(h) = -delta_0 w^2 S + delta'_0 cos(w h) + (M / I_H) S
 * Same variables and value references as the pythonfmu hinge FMU (fmu_sources/).
 * In initialization mode the outputs already hold their initial values (delta_start,
 * delta_dot_start, M_H of the current input), so a master may read them before
 * fmi2ExitInitializationMode.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "buzz_model.h"

const int model_causality[N_REALS] = {
    CAUSALITY_PARAMETER, CAUSALITY_PARAMETER, CAUSALITY_PARAMETER, CAUSALITY_PARAMETER,
    CAUSALITY_PARAMETER, CAUSALITY_PARAMETER, CAUSALITY_INPUT,     CAUSALITY_OUTPUT,
    CAUSALITY_OUTPUT,    CAUSALITY_OUTPUT};

void model_start(ModelData *m) {
    memset(m, 0, sizeof *m);
    m->r[VR_I_H] = START_I_H;
    m->r[VR_K] = START_K;
    m->r[VR_DELTA_START] = START_DELTA_START;
    m->r[VR_DELTA_DOT_START] = START_DELTA_DOT_START;
    m->r[VR_Q_INF] = START_Q_INF;
    m->r[VR_C_REF] = START_C_REF;
    m->r[VR_C_MH] = 0.0;
    model_update(m, 1);
}

void model_update(ModelData *m, int initializing) {
    const double *r = m->r;
    if (initializing) {
        m->r[VR_DELTA] = r[VR_DELTA_START];
        m->r[VR_DELTA_DOT] = r[VR_DELTA_DOT_START];
    }
    m->r[VR_M_H] = r[VR_C_MH] * r[VR_Q_INF] * (r[VR_C_REF] * r[VR_C_REF]);
}

int model_initialize(ModelData *m, char *message, size_t size) {
    const double *r = m->r;
    if (!(isfinite(r[VR_I_H]) && r[VR_I_H] > 0.0)) {
        snprintf(message, size, "I_H=%g kg m^2 is not allowed: need I_H > 0", r[VR_I_H]);
        return 1;
    }
    if (!(isfinite(r[VR_K]) && r[VR_K] >= 0.0)) {
        snprintf(message, size, "k=%g N m/rad is not allowed: need k >= 0", r[VR_K]);
        return 1;
    }
    if (!(isfinite(r[VR_Q_INF]) && r[VR_Q_INF] >= 0.0)) {
        snprintf(message, size, "q_inf=%g Pa is not allowed: need a finite q_inf >= 0",
                 r[VR_Q_INF]);
        return 1;
    }
    if (!(isfinite(r[VR_C_REF]) && r[VR_C_REF] > 0.0)) {
        snprintf(message, size, "c_ref=%g m is not allowed: need a finite c_ref > 0", r[VR_C_REF]);
        return 1;
    }
    if (!(isfinite(r[VR_DELTA_START]) && isfinite(r[VR_DELTA_DOT_START]))) {
        snprintf(message, size,
                 "delta_start=%g rad, delta_dot_start=%g rad/s are not allowed: need finite "
                 "values", r[VR_DELTA_START], r[VR_DELTA_DOT_START]);
        return 1;
    }
    model_update(m, 1);
    return 0;
}

int model_check_state(const ModelData *m, char *message, size_t size) {
    int vr;
    for (vr = 0; vr < N_REALS; vr++)
        if (model_causality[vr] != CAUSALITY_INPUT && !isfinite(m->r[vr])) {
            snprintf(message, size, "variable %d = %g is not finite", vr, m->r[vr]);
            return 1;
        }
    return 0;
}

int model_do_step(ModelData *m, double t, double h, char *message, size_t size) {
    double *r = m->r;
    const double inertia = r[VR_I_H], stiffness = r[VR_K];
    const double moment = r[VR_C_MH] * r[VR_Q_INF] * (r[VR_C_REF] * r[VR_C_REF]);
    const double omega = sqrt(stiffness / inertia);
    const double w2 = omega * omega, wh = omega * h;
    double s, c, cos_wh, accel, delta, delta_dot;
    (void)t;
    if (!isfinite(moment)) {
        snprintf(message, size, "input C_MH = %g is not finite: give a finite hinge moment",
                 r[VR_C_MH]);
        return MODEL_ERROR;
    }
    if (wh < 1e-6) { /* series of S and C: relative error below 1e-13 */
        s = h * (1.0 - wh * wh / 6.0);
        c = 0.5 * h * h * (1.0 - wh * wh / 12.0);
        cos_wh = 1.0 - 0.5 * wh * wh;
    } else {
        double half = sin(0.5 * wh);
        s = sin(wh) / omega;
        c = 2.0 * (half * half) / w2;
        cos_wh = cos(wh);
    }
    accel = moment / inertia;
    delta = r[VR_DELTA];
    delta_dot = r[VR_DELTA_DOT];
    r[VR_DELTA] = delta * cos_wh + delta_dot * s + accel * c;
    r[VR_DELTA_DOT] = -delta * w2 * s + delta_dot * cos_wh + accel * s;
    r[VR_M_H] = moment;
    return MODEL_OK;
}
