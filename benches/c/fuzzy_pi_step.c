/* The fuzzy-PI cascade's step written in plain C, for `cargo bench --bench c_peer`.
 *
 * The figures for scale are a hand-written C loop compiled with
 * gcc -O3 -march=native on another machine. This file is that loop written for prp3's
 * two methods, so both can be timed here, in the same run as prp3:
 *   - sampled: the explicit loop (ZOH plant, position PI, speed PI with the gains from
 *     the lookup surface at the step's e and analytic ec), prp3's `Method::Sampled`;
 *   - trapezoidal: prp3's trapezoidal step (`rust/src/servo/trapezoid.rs`) on the
 *     constants prp3 computes;
 * each as one system and as 8 systems in lockstep (lane arrays; gcc vectorises them).
 *
 * The bench writes every constant (and the lookup table) to a file of doubles; this
 * program reads it, runs each loop `reps` times for `steps` steps, and prints one line
 * per loop: its name, the best ns a step (a system-step for the lane loops) and the final
 * angles of lane 0 and of the last lane (the same for one system), which the bench and
 * `rust/tests/c_peer.rs` compare with prp3's (same arithmetic, same answer).
 * gcc contracts a·b + c into fused multiply-adds at -O3 -march=native and prp3 does not,
 * so the angles agree to rounding, not bit for bit.
 *
 * Usage: fuzzy_pi_step CONSTANTS STEPS_TRAPEZOIDAL STEPS_SAMPLED REPS
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define M 6 /* trapezoidal state: plant (4), integral of the position error, of e */
#define N 4 /* the paper's plant order */
#define L 8 /* lanes */

typedef struct {
    /* trapezoidal step */
    double hh, dz, cwb, cewzp, cewb, cewz, u0;
    double ce[M], cth[M], cw[M], cwa[M], cen[M], wb[M], wz[M], wzp[M], xs[M];
    double nmat[M][M];
    /* sampled step */
    double phi[N][N], gam[N], pcth[N], pcw[N], pcwa[N], pcwb, h_sampled;
    /* both */
    double kpp, kpi, kp0, ki0, ke, kec, kup, kui, range_in, h_trapezoidal;
} Lane;

typedef struct {
    double from, to, duration;
} Move;

typedef struct {
    int nx, ny;
    double xlo, ylo, inv_dx, inv_dy;
    double *v; /* nx·ny nodes, two outputs each, row-major in y */
} Table;

static Lane lanes[L];
static double last_lane_theta; /* the final angle of lane L − 1 in the lane loops */
static Move mv[2]; /* [0]: trapezoidal horizon, [1]: sampled horizon */
static Table tab;

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* q, q', q'' of the 3-4-5 quintic from `from` to `to` over [0, duration]. */
static inline void quintic(const Move *m, double t, double q[3]) {
    double g = t / m->duration;
    g = g < 0 ? 0 : (g > 1 ? 1 : g);
    double s = m->to - m->from, u = 1 - g, gu = g * u;
    q[0] = m->from + s * g * g * g * (10 + g * (-15 + 6 * g));
    int inside = t > 0 && t < m->duration;
    q[1] = inside ? s * 30 * gu * gu / m->duration : 0;
    q[2] = inside ? s * 60 * gu * (1 - 2 * g) / (m->duration * m->duration) : 0;
}

static inline void locate(double v, double lo, double inv, int n, int *i, double *f) {
    double u = (v - lo) * inv;
    u = u > 0 ? u : 0;
    u = u < n - 1 ? u : n - 1;
    int k = (int)u;
    k = k < n - 2 ? k : n - 2;
    *i = k;
    *f = u - k;
}

/* ΔK_P, ΔK_I (the table's two outputs) at (E, EC), bilinear. */
static inline void lookup(double x, double y, double *up, double *ui) {
    int ix, iy;
    double fx, fy;
    locate(x, tab.xlo, tab.inv_dx, tab.nx, &ix, &fx);
    locate(y, tab.ylo, tab.inv_dy, tab.ny, &iy, &fy);
    const double *b = tab.v + 2 * ((long)iy * tab.nx + ix), *r = b + 2 * tab.nx;
    double t0 = b[0] + fx * (b[2] - b[0]), u0 = r[0] + fx * (r[2] - r[0]);
    double t1 = b[1] + fx * (b[3] - b[1]), u1 = r[1] + fx * (r[3] - r[1]);
    *up = t0 + fy * (u0 - t0);
    *ui = t1 + fy * (u1 - t1);
}

static inline double clampr(double v, double r) { return v < -r ? -r : (v > r ? r : v); }

static double sampled(long steps) {
    const Lane *c = &lanes[0];
    double x[N] = {0}, zp = 0, zs = 0, uprev = 0, q[3];
    double h = c->h_sampled;
    for (long k = 0; k < steps; k++) {
        double t = k * h, th = 0, w = 0, wd = c->pcwb * uprev;
        for (int j = 0; j < N; j++) {
            th += c->pcth[j] * x[j];
            w += c->pcw[j] * x[j];
            wd += c->pcwa[j] * x[j];
        }
        quintic(&mv[1], t, q);
        double eps = q[0] - th;
        double wr = c->kpp * eps + c->kpi * zp;
        zp += h * eps;
        double e = wr - w;
        double ec = c->kpp * (q[1] - w) + c->kpi * (q[0] - th) - wd;
        double up, ui;
        lookup(clampr(e * c->ke, c->range_in), clampr(ec * c->kec, c->range_in), &up, &ui);
        double kp = c->kp0 + c->kup * up, ki = c->ki0 + c->kui * ui;
        double u = kp * e + ki * zs;
        zs += h * e;
        uprev = u;
        double xn[N];
        for (int i = 0; i < N; i++) {
            double acc = c->gam[i] * u;
            for (int j = 0; j < N; j++) acc += c->phi[i][j] * x[j];
            xn[i] = acc;
        }
        for (int i = 0; i < N; i++) x[i] = xn[i];
    }
    double th = 0;
    for (int j = 0; j < N; j++) th += c->pcth[j] * x[j];
    return th;
}

/* One trapezoidal step of lane c from x (the arithmetic of prp3's kernel). */
static inline double trap_gains(const Lane *c, const double x[M], double uprev, const double q[3],
                                double *ecprev, double *kp, double *ki, double *cex) {
    double th = 0, w = 0, ce = 0, wd = 0;
    for (int i = 0; i < M; i++) {
        th += c->cth[i] * x[i];
        w += c->cw[i] * x[i];
        ce += c->ce[i] * x[i];
        wd += c->cwa[i] * x[i];
    }
    double e = ce + c->kpp * q[0];
    double ec = c->kpp * (q[1] - w) + c->kpi * (q[0] - th) - (wd + c->cwb * uprev);
    /* prp3 reads the gains at the step's midpoint: e + (h/2)·ec, ec extrapolated. */
    double back = isnan(*ecprev) ? ec : *ecprev;
    *ecprev = ec;
    double eg = e + 0.5 * c->h_trapezoidal * ec, ecg = ec + 0.5 * (ec - back);
    double up, ui;
    lookup(clampr(eg * c->ke, c->range_in), clampr(ecg * c->kec, c->range_in), &up, &ui);
    *kp = c->kp0 + c->kup * up;
    *ki = c->ki0 + c->kui * ui;
    *cex = ce;
    return e;
}

static inline void trap_advance(const Lane *c, double x[M], double kp, double ki, double cex,
                                double rr, double rn) {
    double s_in = c->kpp * rr, ss = s_in + c->kpp * rn, hg = c->hh * (rr + rn);
    double y0[M], cenx = 0;
    for (int i = 0; i < M; i++) {
        double acc = c->wzp[i] * hg;
        for (int j = 0; j < M; j++) acc += c->nmat[i][j] * x[j];
        y0[i] = acc;
        cenx += c->cen[i] * x[i];
    }
    double cey0 = cenx + c->cewzp * hg, dk = ki * c->dz;
    double a = c->hh * (kp * cex + dk * x[M - 1] + kp * ss), b = c->hh * ss;
    double qwb = kp * c->cewb + dk * c->wb[M - 1];
    double qy = kp * cey0 + dk * y0[M - 1] + qwb * a + (kp * c->cewz + dk * c->wz[M - 1]) * b;
    double t1 = a + c->hh * qy / (1 - c->hh * qwb);
    for (int i = 0; i < M; i++) x[i] = y0[i] + c->wb[i] * t1 + c->wz[i] * b;
}

static double trapezoidal(long steps) {
    const Lane *c = &lanes[0];
    double x[M], q[3], qn[3], uprev = c->u0, h = c->h_trapezoidal, ecprev = NAN;
    for (int i = 0; i < M; i++) x[i] = c->xs[i];
    quintic(&mv[0], 0, q);
    for (long k = 0; k < steps; k++) {
        double kp, ki, cex;
        double e = trap_gains(c, x, uprev, q, &ecprev, &kp, &ki, &cex);
        uprev = kp * e + ki * c->dz * x[M - 1];
        quintic(&mv[0], (k + 1) * h, qn);
        trap_advance(c, x, kp, ki, cex, q[0], qn[0]);
        for (int i = 0; i < 3; i++) q[i] = qn[i];
    }
    double th = 0;
    for (int i = 0; i < M; i++) th += c->cth[i] * x[i];
    return th;
}

/* The lane loops keep every constant and state as an array over lanes (structure of
 * arrays) with the lane index innermost, so gcc vectorises each operation across lanes. */
typedef struct {
    double hh[L], dz[L], cwb[L], cewzp[L], cewb[L], cewz[L], kpp[L], kpi[L], kp0[L], ki0[L];
    double ke[L], kec[L], kup[L], kui[L];
    double ce[M][L], cth[M][L], cw[M][L], cwa[M][L], cen[M][L], wb[M][L], wz[M][L], wzp[M][L];
    double ncol[M][M][L]; /* N[i][j] at [i][j] */
    double phi[N][N][L], gam[N][L], pcth[N][L], pcw[N][L], pcwa[N][L], pcwb[L];
} Soa;

static Soa soa;

static void fill_soa(void) {
    for (int l = 0; l < L; l++) {
        const Lane *c = &lanes[l];
        soa.hh[l] = c->hh, soa.dz[l] = c->dz, soa.cwb[l] = c->cwb, soa.cewzp[l] = c->cewzp;
        soa.cewb[l] = c->cewb, soa.cewz[l] = c->cewz, soa.kpp[l] = c->kpp, soa.kpi[l] = c->kpi;
        soa.kp0[l] = c->kp0, soa.ki0[l] = c->ki0, soa.ke[l] = c->ke, soa.kec[l] = c->kec;
        soa.kup[l] = c->kup, soa.kui[l] = c->kui, soa.pcwb[l] = c->pcwb;
        for (int i = 0; i < M; i++) {
            soa.ce[i][l] = c->ce[i], soa.cth[i][l] = c->cth[i], soa.cw[i][l] = c->cw[i];
            soa.cwa[i][l] = c->cwa[i], soa.cen[i][l] = c->cen[i], soa.wb[i][l] = c->wb[i];
            soa.wz[i][l] = c->wz[i], soa.wzp[i][l] = c->wzp[i];
            for (int j = 0; j < M; j++) soa.ncol[i][j][l] = c->nmat[i][j];
        }
        for (int i = 0; i < N; i++) {
            soa.gam[i][l] = c->gam[i], soa.pcth[i][l] = c->pcth[i], soa.pcw[i][l] = c->pcw[i];
            soa.pcwa[i][l] = c->pcwa[i];
            for (int j = 0; j < N; j++) soa.phi[i][j][l] = c->phi[i][j];
        }
    }
}

static double trapezoidal_lanes(long steps) {
    const Soa *c = &soa;
    double x[M][L], uprev[L], ecprev[L], q[3], qn[3], h = lanes[0].h_trapezoidal;
    double range = lanes[0].range_in;
    for (int l = 0; l < L; l++) {
        uprev[l] = lanes[l].u0;
        ecprev[l] = NAN;
        for (int i = 0; i < M; i++) x[i][l] = lanes[l].xs[i];
    }
    quintic(&mv[0], 0, q);
    for (long k = 0; k < steps; k++) {
        quintic(&mv[0], (k + 1) * h, qn);
        double th[L] = {0}, w[L] = {0}, cex[L] = {0}, wd[L] = {0}, cenx[L] = {0};
        double ex[L], ey[L], e[L], kp[L], ki[L], up[L], ui[L];
        for (int i = 0; i < M; i++)
            for (int l = 0; l < L; l++) {
                th[l] += c->cth[i][l] * x[i][l];
                w[l] += c->cw[i][l] * x[i][l];
                cex[l] += c->ce[i][l] * x[i][l];
                wd[l] += c->cwa[i][l] * x[i][l];
                cenx[l] += c->cen[i][l] * x[i][l];
            }
        for (int l = 0; l < L; l++) {
            e[l] = cex[l] + c->kpp[l] * q[0];
            double ec = c->kpp[l] * (q[1] - w[l]) + c->kpi[l] * (q[0] - th[l]) -
                        (wd[l] + c->cwb[l] * uprev[l]);
            double back = isnan(ecprev[l]) ? ec : ecprev[l];
            ecprev[l] = ec;
            ex[l] = clampr((e[l] + 0.5 * h * ec) * c->ke[l], range);
            ey[l] = clampr((ec + 0.5 * (ec - back)) * c->kec[l], range);
        }
        for (int l = 0; l < L; l++) lookup(ex[l], ey[l], &up[l], &ui[l]);
        double y0[M][L], a[L], b[L], t1[L];
        for (int l = 0; l < L; l++) {
            kp[l] = c->kp0[l] + c->kup[l] * up[l];
            ki[l] = c->ki0[l] + c->kui[l] * ui[l];
            uprev[l] = kp[l] * e[l] + ki[l] * c->dz[l] * x[M - 1][l];
        }
        for (int i = 0; i < M; i++) {
            double acc[L];
            for (int l = 0; l < L; l++) acc[l] = c->wzp[i][l] * c->hh[l] * (q[0] + qn[0]);
            for (int j = 0; j < M; j++)
                for (int l = 0; l < L; l++) acc[l] += c->ncol[i][j][l] * x[j][l];
            for (int l = 0; l < L; l++) y0[i][l] = acc[l];
        }
        for (int l = 0; l < L; l++) {
            double hh = c->hh[l], ss = c->kpp[l] * (q[0] + qn[0]), hg = hh * (q[0] + qn[0]);
            double cey0 = cenx[l] + c->cewzp[l] * hg, dk = ki[l] * c->dz[l];
            a[l] = hh * (kp[l] * cex[l] + dk * x[M - 1][l] + kp[l] * ss);
            b[l] = hh * ss;
            double qwb = kp[l] * c->cewb[l] + dk * c->wb[M - 1][l];
            double qy = kp[l] * cey0 + dk * y0[M - 1][l] + qwb * a[l] +
                        (kp[l] * c->cewz[l] + dk * c->wz[M - 1][l]) * b[l];
            t1[l] = a[l] + hh * qy / (1 - hh * qwb);
        }
        for (int i = 0; i < M; i++)
            for (int l = 0; l < L; l++)
                x[i][l] = y0[i][l] + c->wb[i][l] * t1[l] + c->wz[i][l] * b[l];
        for (int i = 0; i < 3; i++) q[i] = qn[i];
    }
    double th = 0, tl = 0;
    for (int i = 0; i < M; i++) {
        th += lanes[0].cth[i] * x[i][0];
        tl += lanes[L - 1].cth[i] * x[i][L - 1];
    }
    last_lane_theta = tl;
    return th;
}

static double sampled_lanes(long steps) {
    const Soa *c = &soa;
    double x[N][L] = {{0}}, zp[L] = {0}, zs[L] = {0}, uprev[L] = {0}, q[3];
    double h = lanes[0].h_sampled, range = lanes[0].range_in;
    for (long k = 0; k < steps; k++) {
        quintic(&mv[1], k * h, q);
        double th[L] = {0}, w[L] = {0}, wd[L], e[L], ex[L], ey[L], up[L], ui[L], u[L];
        for (int l = 0; l < L; l++) wd[l] = c->pcwb[l] * uprev[l];
        for (int j = 0; j < N; j++)
            for (int l = 0; l < L; l++) {
                th[l] += c->pcth[j][l] * x[j][l];
                w[l] += c->pcw[j][l] * x[j][l];
                wd[l] += c->pcwa[j][l] * x[j][l];
            }
        for (int l = 0; l < L; l++) {
            double eps = q[0] - th[l];
            double wr = c->kpp[l] * eps + c->kpi[l] * zp[l];
            zp[l] += h * eps;
            e[l] = wr - w[l];
            double ec = c->kpp[l] * (q[1] - w[l]) + c->kpi[l] * (q[0] - th[l]) - wd[l];
            ex[l] = clampr(e[l] * c->ke[l], range);
            ey[l] = clampr(ec * c->kec[l], range);
        }
        for (int l = 0; l < L; l++) lookup(ex[l], ey[l], &up[l], &ui[l]);
        for (int l = 0; l < L; l++) {
            double kp = c->kp0[l] + c->kup[l] * up[l], ki = c->ki0[l] + c->kui[l] * ui[l];
            u[l] = kp * e[l] + ki * zs[l];
            zs[l] += h * e[l];
            uprev[l] = u[l];
        }
        double xn[N][L];
        for (int i = 0; i < N; i++) {
            for (int l = 0; l < L; l++) xn[i][l] = c->gam[i][l] * u[l];
            for (int j = 0; j < N; j++)
                for (int l = 0; l < L; l++) xn[i][l] += c->phi[i][j][l] * x[j][l];
        }
        for (int i = 0; i < N; i++)
            for (int l = 0; l < L; l++) x[i][l] = xn[i][l];
    }
    double th = 0, tl = 0;
    for (int j = 0; j < N; j++) {
        th += lanes[0].pcth[j] * x[j][0];
        tl += lanes[L - 1].pcth[j] * x[j][L - 1];
    }
    last_lane_theta = tl;
    return th;
}

static void bench(const char *name, double (*f)(long), long steps, int reps, int systems) {
    double best = INFINITY, th = 0;
    for (int r = 0; r < reps; r++) {
        last_lane_theta = NAN;
        double t = now();
        th = f(steps);
        t = now() - t;
        if (t < best) best = t;
    }
    if (isnan(last_lane_theta)) last_lane_theta = th; /* one system: lane 0 is the last */
    printf("%s %.4f %.17g %.17g\n", name, best * 1e9 / ((double)steps * systems), th,
           last_lane_theta);
}

static void need(size_t got, size_t want) {
    if (got != want) {
        fprintf(stderr, "constants file too short\n");
        exit(2);
    }
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s CONSTANTS STEPS_TRAPEZOIDAL STEPS_SAMPLED REPS\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    need(fread(lanes, sizeof(Lane), L, f), L);
    need(fread(mv, sizeof(Move), 2, f), 2);
    double hdr[6];
    need(fread(hdr, sizeof(double), 6, f), 6);
    tab.nx = (int)hdr[0];
    tab.ny = (int)hdr[1];
    tab.xlo = hdr[2];
    tab.ylo = hdr[3];
    tab.inv_dx = hdr[4];
    tab.inv_dy = hdr[5];
    size_t n = 2 * (size_t)tab.nx * tab.ny;
    tab.v = malloc(n * sizeof(double));
    need(fread(tab.v, sizeof(double), n, f), n);
    fclose(f);
    fill_soa();
    long st = atol(argv[2]), ss = atol(argv[3]);
    int reps = atoi(argv[4]);
    bench("trapezoidal", trapezoidal, st, reps, 1);
    bench("trapezoidal_lanes8", trapezoidal_lanes, st, reps, L);
    bench("sampled", sampled, ss, reps, 1);
    bench("sampled_lanes8", sampled_lanes, ss, reps, L);
    return 0;
}
