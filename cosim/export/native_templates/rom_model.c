/* buzzsim native FMU: the trained NFM-MLP ensemble ROM (Zahn & Breitsamter 2020, eqs. 1-3).
 *
 * A line-by-line port of rom/kernels.py (ensemble_step, member_output, steady_nfm,
 * validity_row, mlp_row) with the same floating-point operations in the same order (compile
 * without -ffast-math and with -ffp-contract=off: no reassociation, no fused multiply-add).
 * The one exception is rom.kernels.local_models, which numba compiles with reassociation and
 * contraction (vectorised sums, an order LLVM chooses per machine): there this port uses four
 * partial sums in a fixed order (dot), so the outputs agree with the numba kernels to
 * round-off (about 1e-15 of the output scale), not bit for bit.
 * The trained arrays are the constants of rom_weights.h, written from the model's HDF5 file
 * (layout: rom/persistence.py); normalised units as in rom/kernels.py.
 *
 * Variables: 0 delta (input, rad), 1 C_MH (output), 2 C_MH_std (output). Discrete time with the
 * sample time ROM_SAMPLE_TIME: a communication step h must be n ROM_SAMPLE_TIME (n >= 1, to a
 * relative 1e-9), each of its n samples takes the held input; the outputs are the ensemble mean
 * and population standard deviation of the last sample. At initialization the outputs are
 * those of sample 0 for delta(t_0), with the delay lines started at rest (input history
 * delta(t_0) held, each member's output history its steady NFM output for it).
 * When the model file records the training range (attribute training_delta_max, rad), a
 * |delta| above it is refused (fmi2Error with a message, at initialization or at the step)
 * unless the Boolean parameter allow_extrapolation (value reference BOOLEAN_VR0) is true; then
 * the first step with |delta| above it returns fmi2Warning with a message, once: as the
 * pythonfmu ROM FMU does.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "buzz_model.h"
#include "rom_weights.h"

const int model_causality[N_REALS] = {CAUSALITY_INPUT, CAUSALITY_OUTPUT, CAUSALITY_OUTPUT};

/* normalised Gaussian validity functions (paper eq. 1): psi_i = mu_i / sum_j mu_j with
 * mu_i = exp(-1/2 sum_d ((z_d - c_id) / sigma_id)^2), the largest exponent subtracted first */
static void validity_row(const double *z, const double *centers, const double *sigmas,
                         int n_models, double *out) {
    double emax = -INFINITY, total = 0.0;
    int i, d;
    for (i = 0; i < n_models; i++) {
        double s = 0.0;
        for (d = 0; d < ROM_P; d++) {
            double r = (z[d] - centers[i * ROM_P + d]) / sigmas[i * ROM_P + d];
            s += r * r;
        }
        out[i] = -0.5 * s;
        if (out[i] > emax) emax = out[i];
    }
    for (i = 0; i < n_models; i++) {
        out[i] = exp(out[i] - emax);
        total += out[i];
    }
    for (i = 0; i < n_models; i++) out[i] /= total;
}

/* MLP (paper eq. 2): o = w3 . tanh(w2 tanh(w1 v + b1) + b2) + b3 */
static double mlp_row(int j, const double *v, double *h1, double *h2) {
    double o;
    int a, c;
    for (a = 0; a < ROM_H1; a++) {
        double s = ROM_B1[j][a];
        for (c = 0; c < ROM_D_IN; c++) s += ROM_W1[j][a][c] * v[c];
        h1[a] = tanh(s);
    }
    for (a = 0; a < ROM_H2; a++) {
        double s = ROM_B2[j][a];
        for (c = 0; c < ROM_H1; c++) s += ROM_W2[j][a][c] * h1[c];
        h2[a] = tanh(s);
    }
    o = ROM_B3[j];
    for (a = 0; a < ROM_H2; a++) o += ROM_W3[j][a] * h2[a];
    return o;
}

/* sum_l a[l] b[l] with four partial sums (lags l = 0, 1, 2, 3 mod 4, then (s0 + s1) + (s2 + s3)
 * and the remaining lags in order): independent chains the CPU overlaps, a fixed order */
static double dot(const double *a, const double *b, int n) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0, s;
    int l = 0;
    for (; l + 3 < n; l += 4) {
        s0 += a[l] * b[l];
        s1 += a[l + 1] * b[l + 1];
        s2 += a[l + 2] * b[l + 2];
        s3 += a[l + 3] * b[l + 3];
    }
    s = (s0 + s1) + (s2 + s3);
    for (; l < n; l++) s += a[l] * b[l];
    return s;
}

/* NFM output (eq. 1) of member j for x_k = [u_k .. u_{k-m}, y_{k-1} .. y_{k-n}] */
static double nfm_from_windows(ModelData *md, int j, int pu, const double *yrow, int py) {
    const int nlm = (int)ROM_N_LM[j];
    double out = 0.0;
    int d, i, lag;
    for (d = 0; d < ROM_P; d++) {
        if (ROM_PREM_KIND[d] == 0)
            md->z[d] = md->ubuf[pu + ROM_PREM_DELAY[d]];
        else
            md->z[d] = yrow[py + ROM_PREM_DELAY[d] - 1];
    }
    validity_row(md->z, &ROM_CENTERS[j][0][0], &ROM_SIGMAS[j][0][0], nlm, md->phi);
    /* local models y_i = w_i0 + sum_l b_il u_{k-l} + sum_l a_il y_{k-1-l} (rom.kernels.
     * local_models, which numba may reassociate: there the sums agree to round-off) */
    for (i = 0; i < nlm; i++) {
        const double *w = ROM_W[j][i];
        md->acc[i] = w[0] + dot(w + 1, md->ubuf + pu, ROM_M + 1) + dot(w + ROM_M + 2, yrow + py, ROM_N);
    }
    for (i = 0; i < nlm; i++) out += md->phi[i] * md->acc[i];
    return out;
}

/* NFM output of member j for the input held at un and the output history held at y */
static double nfm_held(ModelData *md, int j, double un, double y) {
    const int nlm = (int)ROM_N_LM[j];
    double out = 0.0;
    int d, i, lag;
    for (d = 0; d < ROM_P; d++) md->z[d] = ROM_PREM_KIND[d] == 0 ? un : y;
    validity_row(md->z, &ROM_CENTERS[j][0][0], &ROM_SIGMAS[j][0][0], nlm, md->phi);
    for (i = 0; i < nlm; i++) {
        const double *w = ROM_W[j][i];
        double s = w[0];
        for (lag = 0; lag < ROM_M + 1; lag++) s += w[1 + lag] * un;
        for (lag = 0; lag < ROM_N; lag++) s += w[ROM_M + 2 + lag] * y;
        out += md->phi[i] * s;
    }
    return out;
}

/* steady NFM output y* = F(un, .., un, y*, .., y*) (eq. 3 at rest): Newton from 0 with a
 * finite-difference slope and steps limited to 1; 0 if it does not converge in 100 steps */
static double steady_nfm(ModelData *md, int j, double un) {
    double y = 0.0;
    int it;
    for (it = 0; it < 100; it++) {
        double g = nfm_held(md, j, un, y) - y;
        double h = 1e-7 * (1.0 + fabs(y));
        double gh = nfm_held(md, j, un, y + h) - (y + h);
        double slope = (gh - g) / h;
        double step;
        if (!isfinite(slope) || slope == 0.0) return 0.0;
        step = -g / slope;
        if (step > 1.0)
            step = 1.0;
        else if (step < -1.0)
            step = -1.0;
        y += step;
        if (fabs(step) <= 1e-13 * (1.0 + fabs(y))) return y;
    }
    return 0.0;
}

/* one recurrent step of the ensemble (eq. 3): new input u_k -> mean and std of C_MH_k */
static void ensemble_step(ModelData *md, double u_k, double *mean_out, double *std_out) {
    const int lu = ROM_M + 1;
    const double un = (u_k - ROM_NORM[0]) / ROM_NORM[1];
    double mean = 0.0, var = 0.0;
    int i, j, c, lag, pu, py, py_new;
    if (md->pos[2] == 0) {
        for (i = 0; i < 2 * lu; i++) md->ubuf[i] = un;
        for (j = 0; j < ROM_J; j++) {
            double ys = steady_nfm(md, j, un);
            for (lag = 0; lag < 2 * ROM_N; lag++) md->ybuf[j][lag] = ys;
        }
        md->pos[0] = 0;
        md->pos[1] = 0;
        md->pos[2] = 1;
    }
    pu = md->pos[0] > 0 ? (int)md->pos[0] - 1 : lu - 1;
    md->ubuf[pu] = un;
    md->ubuf[pu + lu] = un;
    md->pos[0] = pu;
    py = (int)md->pos[1];
    py_new = py > 0 ? py - 1 : ROM_N - 1;
    for (j = 0; j < ROM_J; j++) {
        double *yrow = md->ybuf[j];
        double yhat = nfm_from_windows(md, j, pu, yrow, py);
        double o;
        for (c = 0; c < ROM_DM + 1; c++)
            md->v[c] = (md->ubuf[pu + c] - ROM_IN_OFF[j][c]) / ROM_IN_SC[j][c];
        md->v[ROM_DM + 1] = (yhat - ROM_IN_OFF[j][ROM_DM + 1]) / ROM_IN_SC[j][ROM_DM + 1];
        for (c = 0; c < ROM_DM; c++)
            md->v[ROM_DM + 2 + c] =
                (yrow[py + c] - ROM_IN_OFF[j][ROM_DM + 2 + c]) / ROM_IN_SC[j][ROM_DM + 2 + c];
        o = mlp_row(j, md->v, md->h1, md->h2);
        md->y_members[j] = yhat + ROM_OUT_OFF[j] + ROM_OUT_SC[j] * o;
        /* the oldest output of member j is used: overwrite it with the newest */
        yrow[py_new] = yhat;
        yrow[py_new + ROM_N] = yhat;
    }
    md->pos[1] = py_new;
    for (j = 0; j < ROM_J; j++) {
        md->y_members[j] = ROM_NORM[2] + ROM_NORM[3] * md->y_members[j];
        mean += md->y_members[j];
    }
    mean /= ROM_J;
    for (j = 0; j < ROM_J; j++) {
        double e = md->y_members[j] - mean;
        var += e * e;
    }
    *mean_out = mean;
    *std_out = sqrt(var / ROM_J);
}

void model_start(ModelData *m) {
    memset(m, 0, sizeof *m);
    m->r[VR_DELTA] = 0.0;
}

void model_update(ModelData *m, int initializing) {
    /* in initialization mode the outputs are those fmi2ExitInitializationMode will compute
     * (sample 0 for the current input), computed on a scratch copy of the delay lines */
    if (initializing && isfinite(m->r[VR_DELTA])) {
        ModelData scratch = *m;
        scratch.pos[2] = 0;
        ensemble_step(&scratch, scratch.r[VR_DELTA], &m->r[VR_C_MH], &m->r[VR_C_MH_STD]);
    }
}

/* the input for the coming samples (`when`: "at initialization", "at t=... s") */
static int check_input(const ModelData *m, const char *when, char *message, size_t size) {
    if (!isfinite(m->r[VR_DELTA])) {
        snprintf(message, size, "input delta = %g rad is not finite: give a finite deflection",
                 m->r[VR_DELTA]);
        return 1;
    }
    if (ROM_DELTA_MAX > 0.0 && !m->b[0] && fabs(m->r[VR_DELTA]) > ROM_DELTA_MAX) {
        snprintf(message, size,
                 "delta=%.4g rad %s is outside the training range |delta| <= %.4g rad of "
                 "this ROM: refused (set the parameter allow_extrapolation=true to let the ROM "
                 "extrapolate)",
                 m->r[VR_DELTA], when, ROM_DELTA_MAX);
        return 1;
    }
    return 0;
}

int model_check_state(const ModelData *m, char *message, size_t size) {
    int i, j;
    if (m->pos[0] < 0 || m->pos[0] > ROM_M) {
        snprintf(message, size, "input ring position %lld is not in 0 .. %d", m->pos[0], ROM_M);
        return 1;
    }
    if (m->pos[1] < 0 || m->pos[1] > (ROM_N > 0 ? ROM_N - 1 : 0)) {
        snprintf(message, size, "output ring position %lld is not in 0 .. %d", m->pos[1],
                 ROM_N > 0 ? ROM_N - 1 : 0);
        return 1;
    }
    if ((m->pos[2] != 0 && m->pos[2] != 1) || (m->warned != 0 && m->warned != 1) ||
        (m->b[0] != 0 && m->b[0] != 1)) {
        snprintf(message, size, "a flag (started %lld, warned %d, allow_extrapolation %d) is not "
                 "0 or 1", m->pos[2], m->warned, m->b[0]);
        return 1;
    }
    if (m->n_steps < 0) {
        snprintf(message, size, "sample count %lld is negative", m->n_steps);
        return 1;
    }
    for (i = 0; i < 2 * (ROM_M + 1); i++)
        if (!isfinite(m->ubuf[i])) {
            snprintf(message, size, "input delay line entry %d is not finite", i);
            return 1;
        }
    for (j = 0; j < ROM_J; j++)
        for (i = 0; i < 2 * ROM_N; i++)
            if (!isfinite(m->ybuf[j][i])) {
                snprintf(message, size, "output delay line %d entry %d is not finite", j, i);
                return 1;
            }
    return 0;
}

int model_initialize(ModelData *m, char *message, size_t size) {
    if (check_input(m, "at initialization", message, size)) return 1;
    m->pos[2] = 0;
    m->n_steps = 0;
    ensemble_step(m, m->r[VR_DELTA], &m->r[VR_C_MH], &m->r[VR_C_MH_STD]);
    m->n_steps = 1;
    return 0;
}

int model_do_step(ModelData *m, double t, double h, char *message, size_t size) {
    const double n_real = floor(h / ROM_SAMPLE_TIME + 0.5);
    char when[64];
    long n, k;
    if (n_real < 1.0 || n_real > 1e15 ||
        fabs(n_real * ROM_SAMPLE_TIME - h) > 1e-9 * fmax(fabs(n_real * ROM_SAMPLE_TIME), fabs(h))) {
        snprintf(message, size,
                 "communication step %.17g s is not a whole multiple of the ROM sample time "
                 "%.17g s: use n * %.17g s with n >= 1",
                 h, ROM_SAMPLE_TIME, ROM_SAMPLE_TIME);
        return MODEL_ERROR;
    }
    snprintf(when, sizeof when, "at t=%.6g s", t);
    if (check_input(m, when, message, size)) return MODEL_ERROR;
    n = (long)n_real;
    for (k = 0; k < n; k++) ensemble_step(m, m->r[VR_DELTA], &m->r[VR_C_MH], &m->r[VR_C_MH_STD]);
    m->n_steps += n;
    /* extrapolation allowed: one warning when delta leaves the training range */
    if (ROM_DELTA_MAX > 0.0 && !m->warned && fabs(m->r[VR_DELTA]) > ROM_DELTA_MAX) {
        m->warned = 1;
        snprintf(message, size,
                 "delta=%.4g rad at t=%.6g s is outside the training range |delta| <= %.4g rad: "
                 "the ROM extrapolates from here on",
                 m->r[VR_DELTA], t + h, ROM_DELTA_MAX);
        return MODEL_WARNING;
    }
    return MODEL_OK;
}
