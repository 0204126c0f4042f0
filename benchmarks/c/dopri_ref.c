/*
 * dopri_ref.c -- the project's C speed reference for one frictional run of Reut's column.
 *
 * What it is
 *   A plain-C clone of the step of scipy.integrate.RK45 (explicit Dormand-Prince 5(4)), written
 *   for the reut project and used ONLY as a speed reference by benchmarks/bench_simulate.py: the
 *   "same algorithm, hand-written in C, specialised to one problem" yardstick against which the
 *   compiled integrator of reut (reut.simulate, method "dopri5") is timed side by side, as a
 *   ratio, in one run. It is not part of the package and nothing in reut calls it.
 *
 * What it computes
 *   The nonlinear motion of the two-link column (the double pendulum with its rigid blade) of
 *   Bigoni & Misseroni (2020), Eq. (10), state y = (alpha1, alpha2, omega1, omega2) [rad, rad/s],
 *   under the Reut load produced by friction on the cylinder moving at v_p (Sect. 3):
 *     - the load P = R mu(v_rel) of Eq. (32), with the sliding speed of Eq. (33),
 *           v_rel = v_p + l1 sin(alpha1) (omega2 - omega1);
 *     - Coulomb's sign regularised as in Martins et al. (1990), read as reut reads it
 *       (src/reut/friction.py): with x = v_rel / |v_p| and the band half-width e = eps,
 *           sgn_e(x) = sign(x) for |x| >= e,   (x / e)(2 - |x| / e) otherwise,
 *       and R mu_d = P0 (the load in the straight configuration, v_p > 0);
 *     - P entering Eq. (10) as the Reut load of Eq. (8) and Table 1:
 *           Q1 = l1 P sin(alpha1),  Q2 = -Q1;
 *     - the run stops, like reut.simulate, when the contact point leaves the blade,
 *       |c| = l3/2 with c of Eq. (2), or when max |alpha_i| reaches ALPHA_MAX (pi); the
 *       crossing is located by bisection on the 4th-order dense output.
 *
 * The integrator (as scipy's RK45 and reut's dopri5, so that step counts match)
 *   Dormand-Prince 5(4) tableau with FSAL; RMS error norm with scale atol + max(|y|, |y_new|)
 *   rtol; new step |h| * min(10, 0.9 err^(-1/5)) after an accepted step (never growing right
 *   after a rejection), |h| * max(0.2, 0.9 err^(-1/5)) after a rejected one; scipy's first-step
 *   heuristic; no largest step; the smallest step 10 ulp(t).
 *
 * Parameters
 *   The column's and the rig's values are compile-time constants (so that the compiler can fold
 *   them, as a hand-specialised code would); the defaults are the bigoni2020 preset (Appendix B),
 *   and bench_simulate.py passes the preset's values with -DREF_L1=... etc. at build time.
 *   Point masses at the hinge or the tip are not modelled (the preset has none).
 *
 * Build and use (bench_simulate.py does this in a temporary folder, never in the source tree):
 *   cc -O2 -o dopri_ref dopri_ref.c -lm
 *   ./dopri_ref [REPEAT=10] [P0=15] [RTOL=1e-8] [ATOL=1e-10] [T_END=10] [ALPHA1=-0.2]
 *               [ALPHA2=-0.2]
 *   It integrates once untimed, then REPEAT timed times from rest, and prints one line of JSON:
 *   median seconds per run, counters, the status and the final time and state.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

/* -- the column and the rig (SI units), bigoni2020 unless given with -D ---------------------- */
#ifndef REF_L1
#define REF_L1 0.120
#endif
#ifndef REF_L2
#define REF_L2 0.120
#endif
#ifndef REF_L3
#define REF_L3 0.250
#endif
#ifndef REF_RHO1
#define REF_RHO1 0.322
#endif
#ifndef REF_RHO2
#define REF_RHO2 0.322
#endif
#ifndef REF_RHO3
#define REF_RHO3 0.439
#endif
#ifndef REF_K1
#define REF_K1 0.531
#endif
#ifndef REF_K2
#define REF_K2 0.531
#endif
#ifndef REF_C1
#define REF_C1 0.012
#endif
#ifndef REF_C2
#define REF_C2 0.012
#endif
#ifndef REF_VP
#define REF_VP 0.020
#endif
#ifndef REF_EPS
#define REF_EPS 0.04
#endif
#define ALPHA_MAX 3.14159265358979323846

/* inertia coefficients of Eq. (10): m11 a1'' + m12 cos(a1 - a2) a2'' + ..., and so on */
static const double M11 = REF_RHO1 * REF_L1 * REF_L1 * REF_L1 / 3.0
                          + REF_RHO3 * REF_L1 * REF_L1 * REF_L3
                          + REF_RHO2 * REF_L1 * REF_L1 * REF_L2;
static const double M12 = REF_RHO3 * REF_L1 * REF_L2 * REF_L3
                          + REF_RHO2 * REF_L1 * REF_L2 * REF_L2 / 2.0;
static const double M22 = REF_RHO3 * (REF_L2 * REF_L2 * REF_L3
                                      + REF_L3 * REF_L3 * REF_L3 / 12.0)
                          + REF_RHO2 * REF_L2 * REF_L2 * REF_L2 / 3.0;

#define NY 4

typedef struct {
    double P0;     /* R mu_d [N] */
    long n_rhs;    /* right-hand-side evaluations of the current run */
} field_t;

/* Martins' regularised sign of x = v_rel / |v_p|, half-width REF_EPS */
static inline double sgn_reg(double x)
{
    const double ax = fabs(x);
    if (ax >= REF_EPS) return x > 0.0 ? 1.0 : -1.0;
    return (x / REF_EPS) * (2.0 - ax / REF_EPS);
}

static inline double sliding_speed(const double *y)
{
    return REF_VP + REF_L1 * sin(y[0]) * (y[3] - y[2]); /* Eq. (33) */
}

/* dy/dt of Eq. (10) under the friction load */
static inline void field(field_t *fd, const double *y, double *dy)
{
    const double a1 = y[0], a2 = y[1], w1 = y[2], w2 = y[3];
    const double s1 = sin(a1), sd = sin(a1 - a2), cd = cos(a1 - a2);
    const double v_rel = REF_VP + REF_L1 * s1 * (w2 - w1);
    const double P = fd->P0 * sgn_reg(v_rel / fabs(REF_VP)); /* Eq. (32) */
    const double Q1 = REF_L1 * P * s1;                        /* Eq. (8), Table 1 */
    /* Eq. (10) as  [m11, b; b, m22] (a1'', a2'') = (f1, f2),  b = m12 cos(a1 - a2) */
    const double f1 = -(M12 * w2 * w2 * sd + REF_K1 * a1 + REF_K2 * (a1 - a2)
                        + REF_C1 * w1 + REF_C2 * (w1 - w2)) + Q1;
    const double f2 = M12 * w1 * w1 * sd + REF_K2 * (a1 - a2) + REF_C2 * (w1 - w2) - Q1;
    const double b = M12 * cd;
    const double inv_det = 1.0 / (M11 * M22 - b * b);
    dy[0] = w1;
    dy[1] = w2;
    dy[2] = (M22 * f1 - b * f2) * inv_det;
    dy[3] = (M11 * f2 - b * f1) * inv_det;
    fd->n_rhs++;
}

/* event margins, positive while the run goes on: the blade (Eq. (2)) and the angle limit */
static inline double margin(int which, const double *y)
{
    if (which == 0)
        return 0.5 * REF_L3 - fabs((REF_L1 * sin(y[0]) + REF_L2 * sin(y[1])) / cos(y[1]));
    return ALPHA_MAX - fmax(fabs(y[0]), fabs(y[1]));
}

/* -- Dormand-Prince 5(4): nodes are implicit (autonomous system) ----------------------------- */
static const double TA[6][5] = {
    {0.0, 0.0, 0.0, 0.0, 0.0},
    {1.0 / 5.0, 0.0, 0.0, 0.0, 0.0},
    {3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0},
    {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0},
    {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0},
    {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0},
};
static const double TB[6] = {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0,
                             -2187.0 / 6784.0, 11.0 / 84.0};
/* error weights (5th minus 4th order, on the 7 stages incl. FSAL) */
static const double TE[7] = {-71.0 / 57600.0, 0.0, 71.0 / 16695.0, -71.0 / 1920.0,
                             17253.0 / 339200.0, -22.0 / 525.0, 1.0 / 40.0};
/* 4th-order dense output: y(t + x h) = y + h sum_k (sum_j K_j TP[j][k]) x^(k+1) */
static const double TP[7][4] = {
    {1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0,
     -12715105075.0 / 11282082432.0},
    {0.0, 0.0, 0.0, 0.0},
    {0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0,
     87487479700.0 / 32700410799.0},
    {0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0,
     -10690763975.0 / 1880347072.0},
    {0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0,
     701980252875.0 / 199316789632.0},
    {0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0,
     -1453857185.0 / 822651844.0},
    {0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0},
};

enum { COMPLETED = 0, OFF_BLADE = 1, ANGLE_LIMIT = 2, STEP_TOO_SMALL = -1 };
static const char *status_name(int s)
{
    switch (s) {
    case COMPLETED: return "completed";
    case OFF_BLADE: return "off_blade";
    case ANGLE_LIMIT: return "angle_limit";
    default: return "step_too_small";
    }
}


typedef struct {
    double rtol, atol;
    field_t fd;
} solver_t;

typedef struct {
    double t, y[NY];
    long n_rhs, n_accepted, n_rejected, n_band;
    int status;
} run_t;

static inline double rms(const double *v)
{
    double sq = 0.0;
    for (int i = 0; i < NY; i++) sq += v[i] * v[i];
    return sqrt(sq / NY);
}

/* One trial step of size h from y, with k[0] = f(y) already set: fills k[1..6] (k[6] is
 * f(y_new), first stage of the next step) and y_new; returns scipy's RMS error norm. */
static double trial_step(solver_t *sv, const double *y, double h, double k[7][NY],
                         double *y_new)
{
    double ys[NY], r[NY];
    for (int s = 1; s < 6; s++) {
        for (int i = 0; i < NY; i++) {
            double sum = 0.0;
            for (int j = 0; j < s; j++) sum += TA[s][j] * k[j][i];
            ys[i] = y[i] + h * sum;
        }
        field(&sv->fd, ys, k[s]);
    }
    for (int i = 0; i < NY; i++) {
        double sum = 0.0;
        for (int j = 0; j < 6; j++) sum += TB[j] * k[j][i];
        y_new[i] = y[i] + h * sum;
    }
    field(&sv->fd, y_new, k[6]);
    for (int i = 0; i < NY; i++) {
        double e = 0.0;
        for (int j = 0; j < 7; j++) e += TE[j] * k[j][i];
        r[i] = h * e / (sv->atol + fmax(fabs(y[i]), fabs(y_new[i])) * sv->rtol);
    }
    return rms(r);
}

/* scipy's select_initial_step for an error estimator of order 4 */
static double first_step(solver_t *sv, const double *y, const double *f, double t_end)
{
    double v[NY], y1[NY], f1[NY];
    for (int i = 0; i < NY; i++) v[i] = y[i] / (sv->atol + fabs(y[i]) * sv->rtol);
    const double d0 = rms(v);
    for (int i = 0; i < NY; i++) v[i] = f[i] / (sv->atol + fabs(y[i]) * sv->rtol);
    const double d1 = rms(v);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = fmin(h0, t_end);
    for (int i = 0; i < NY; i++) y1[i] = y[i] + h0 * f[i];
    field(&sv->fd, y1, f1);
    for (int i = 0; i < NY; i++) v[i] = (f1[i] - f[i]) / (sv->atol + fabs(y[i]) * sv->rtol);
    const double d2 = rms(v) / h0;
    const double h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                                                   : pow(0.01 / fmax(d1, d2), 1.0 / 5.0);
    return fmin(fmin(100.0 * h0, h1), t_end);
}

/* the 4th-order interpolant of the step (t0, y0) -> t0 + h, evaluated at tq */
static void dense(double tq, double t0, double h, const double *y0, double k[7][NY],
                  double *out)
{
    const double x = (tq - t0) / h;
    for (int i = 0; i < NY; i++) {
        double poly = 0.0, xp = 1.0;
        for (int c = 0; c < 4; c++) {
            double q = 0.0;
            for (int j = 0; j < 7; j++) q += k[j][i] * TP[j][c];
            xp *= x;
            poly += q * xp;
        }
        out[i] = y0[i] + h * poly;
    }
}

static void solve(double P0, double t_end, const double *y0, double rtol, double atol,
                  run_t *run)
{
    solver_t sv = {rtol, atol, {P0, 0}};
    double t = 0.0, y[NY], y_new[NY], k[7][NY], g_old[2];
    long n_acc = 0, n_rej = 0, n_band = 0;
    int status = COMPLETED;

    for (int i = 0; i < NY; i++) y[i] = y0[i];
    field(&sv.fd, y, k[0]);
    double h_abs = first_step(&sv, y, k[0], t_end);
    for (int w = 0; w < 2; w++) g_old[w] = margin(w, y);

    while (t < t_end) {
        const double min_step = 10.0 * fabs(nextafter(t, INFINITY) - t);
        if (h_abs < min_step) h_abs = min_step;
        double h, t_new;
        int rejected = 0;
        for (;;) { /* trial steps until one is accepted */
            if (h_abs < min_step) {
                status = STEP_TOO_SMALL;
                goto done;
            }
            t_new = t + h_abs;
            if (t_new > t_end) t_new = t_end;
            h = t_new - t;
            h_abs = fabs(h);
            const double err = trial_step(&sv, y, h, k, y_new);
            if (err < 1.0) {
                double factor = err == 0.0 ? 10.0 : fmin(10.0, 0.9 * pow(err, -0.2));
                if (rejected && factor > 1.0) factor = 1.0;
                h_abs *= factor;
                break;
            }
            h_abs *= fmax(0.2, 0.9 * pow(err, -0.2)); /* fmax drops a NaN error: 0.2 */
            rejected = 1;
            n_rej++;
        }
        n_acc++;
        if (fabs(sliding_speed(y_new)) < REF_EPS * fabs(REF_VP)) n_band++;

        /* events: a margin turning non-positive within the step, located by bisection */
        int ev = -1;
        double t_stop = t_new, g_new[2];
        for (int w = 0; w < 2; w++) {
            g_new[w] = margin(w, y_new);
            if (!(g_old[w] > 0.0) || g_new[w] > 0.0) continue;
            double lo = t, hi = t_new, yq[NY];
            for (int it = 0; it < 200 && hi - lo > 4.0 * 2.220446049250313e-16 * (1.0 + fabs(hi));
                 it++) {
                const double mid = 0.5 * (lo + hi);
                dense(mid, t, h, y, k, yq);
                if (margin(w, yq) > 0.0) lo = mid;
                else hi = mid;
            }
            if (ev < 0 || hi < t_stop) {
                t_stop = hi;
                ev = w;
            }
        }
        if (ev >= 0) {
            dense(t_stop, t, h, y, k, y_new);
            t = t_stop;
            for (int i = 0; i < NY; i++) y[i] = y_new[i];
            status = ev == 0 ? OFF_BLADE : ANGLE_LIMIT;
            break;
        }
        t = t_new;
        for (int i = 0; i < NY; i++) {
            y[i] = y_new[i];
            k[0][i] = k[6][i]; /* FSAL */
        }
        g_old[0] = g_new[0];
        g_old[1] = g_new[1];
    }
done:
    run->t = t;
    for (int i = 0; i < NY; i++) run->y[i] = y[i];
    run->n_rhs = sv.fd.n_rhs;
    run->n_accepted = n_acc;
    run->n_rejected = n_rej;
    run->n_band = n_band;
    run->status = status;
}

/* -- driver --------------------------------------------------------------------------------- */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double arg_number(int argc, char **argv, int i, double fallback)
{
    if (argc <= i) return fallback;
    char *end;
    const double v = strtod(argv[i], &end);
    if (end == argv[i] || *end != '\0' || !isfinite(v)) {
        fprintf(stderr, "dopri_ref: argument %d = '%s' is not a finite number\n", i, argv[i]);
        exit(2);
    }
    return v;
}

/* a JSON number; Python's json reads NaN and Infinity */
static void put_number(double v)
{
    if (isnan(v)) printf("NaN");
    else if (isinf(v)) printf(v > 0 ? "Infinity" : "-Infinity");
    else printf("%.17g", v);
}

int main(int argc, char **argv)
{
    if (argc > 8) {
        fprintf(stderr, "usage: dopri_ref [REPEAT] [P0] [RTOL] [ATOL] [T_END] [ALPHA1] "
                        "[ALPHA2]\n");
        return 2;
    }
    const double repeat_arg = arg_number(argc, argv, 1, 10.0);
    const double P0 = arg_number(argc, argv, 2, 15.0);
    const double rtol = arg_number(argc, argv, 3, 1e-8);
    const double atol = arg_number(argc, argv, 4, 1e-10);
    const double t_end = arg_number(argc, argv, 5, 10.0);
    const double y0[NY] = {arg_number(argc, argv, 6, -0.2), arg_number(argc, argv, 7, -0.2),
                           0.0, 0.0};
    if (!(repeat_arg >= 1 && repeat_arg <= 1e6) || !(rtol > 0 && rtol < 1) || !(atol > 0)
        || !(t_end > 0)) {
        fprintf(stderr, "dopri_ref: need 1 <= REPEAT <= 1e6, 0 < RTOL < 1, ATOL > 0, "
                        "T_END > 0\n");
        return 2;
    }
    const int repeat = (int)repeat_arg;
    double *seconds = malloc((size_t)repeat * sizeof *seconds);
    if (seconds == NULL) return 3;

    run_t run;
    double checksum = 0.0;
    solve(P0, t_end, y0, rtol, atol, &run); /* untimed: warm caches and clocks */
    for (int r = 0; r < repeat; r++) {
        const double t0 = now();
        solve(P0, t_end, y0, rtol, atol, &run);
        seconds[r] = now() - t0;
        checksum += run.y[0]; /* keeps every run observable */
    }
    qsort(seconds, (size_t)repeat, sizeof *seconds, by_value);
    const double median = repeat % 2 ? seconds[repeat / 2]
                                     : 0.5 * (seconds[repeat / 2 - 1] + seconds[repeat / 2]);

    printf("{\"seconds\": ");
    put_number(median);
    printf(", \"seconds_min\": ");
    put_number(seconds[0]);
    printf(", \"repeat\": %d, \"n_rhs\": %ld, \"n_steps\": %ld, \"n_rejected\": %ld, "
           "\"n_band\": %ld, \"status\": \"%s\", \"final_time\": ",
           repeat, run.n_rhs, run.n_accepted, run.n_rejected, run.n_band,
           status_name(run.status));
    put_number(run.t);
    printf(", \"final_state\": [");
    for (int i = 0; i < NY; i++) {
        if (i) printf(", ");
        put_number(run.y[i]);
    }
    printf("], \"checksum\": ");
    put_number(checksum / repeat);
    printf("}\n");
    free(seconds);
    return 0;
}
