/* The yardstick of bench/bench_sweep.py: a plain fixed-step RK4 of the `paper` model's biased swimming
 * turn (eq. 1-8 and 11-13 as thunnus implements them for a beating tail: quadratic drag times k, the
 * two-plate yaw moment, the sway drag's yaw moment, Lighthill's mean thrust along the tail angle, the
 * Coriolis and Munk terms), over a grid of tail angles and k. One core, no vectorisation tricks.
 *
 * usage: rk4_biased CONSTANTS_FILE N_THETA THETA0_DEG THETA1_DEG N_K K0 K1 DURATION_S DT_S
 * CONSTANTS_FILE holds, whitespace-separated: rho Aw Cdx Ap Cdy yaw_lever(D1^3 A1 + D2^3 A2)
 *   yaw_factor sway_lever(A2 D2 - A1 D1)/2 l_tail m m11 m22 m26 Minv(9 values, row-major)
 *   m_l H Hslope omega kappa x0 y0
 * Prints: elapsed seconds of the integration, then per run "theta_deg k x y psi u v r" at the end.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef struct {
    double rho, Aw, Cdx, Ap, Cdy, yaw_lever, yaw_factor, sway_lever, l_tail, m, m11, m22, m26;
    double Minv[9];
    double ml, H, Hs, omega, kappa, x0, y0;
} Constants;

static void rhs(const Constants *c, double k, double sn, double cs, const double *s, double *d) {
    double psi = s[2], u = s[3], v = s[4], r = s[5];
    double X = -0.5 * c->rho * c->Aw * k * c->Cdx * fabs(u) * u;
    double Y = -0.5 * c->rho * c->Ap * k * c->Cdy * fabs(v) * v;
    double N = -0.5 * c->rho * k * c->Cdy * c->yaw_factor * c->yaw_lever * fabs(r) * r;
    N += 0.5 * c->rho * k * c->Cdy * c->sway_lever * fabs(v) * v;
    double T = 0.25 * c->ml * (c->H * c->H * (c->omega * c->omega - c->kappa * c->kappa * u * u) - u * u * c->Hs * c->Hs);
    X += T * cs;
    Y -= T * sn;
    N += T * c->l_tail * sn;
    X += (c->m + c->m22) * v * r + c->m26 * r * r;
    Y += -(c->m + c->m11) * u * r;
    N += (c->m11 - c->m22) * u * v - c->m26 * u * r;
    d[0] = u * cos(psi) - v * sin(psi);
    d[1] = u * sin(psi) + v * cos(psi);
    d[2] = r;
    d[3] = c->Minv[0] * X + c->Minv[1] * Y + c->Minv[2] * N;
    d[4] = c->Minv[3] * X + c->Minv[4] * Y + c->Minv[5] * N;
    d[5] = c->Minv[6] * X + c->Minv[7] * Y + c->Minv[8] * N;
}

int main(int argc, char **argv) {
    if (argc != 10) {
        fprintf(stderr, "usage: %s CONSTANTS N_THETA TH0 TH1 N_K K0 K1 DURATION DT\n", argv[0]);
        return 2;
    }
    Constants c;
    FILE *f = fopen(argv[1], "r");
    if (!f) { perror(argv[1]); return 2; }
    double *fields[] = {&c.rho, &c.Aw, &c.Cdx, &c.Ap, &c.Cdy, &c.yaw_lever, &c.yaw_factor, &c.sway_lever,
                        &c.l_tail, &c.m, &c.m11, &c.m22, &c.m26};
    for (int i = 0; i < 13; i++) if (fscanf(f, "%lf", fields[i]) != 1) { fprintf(stderr, "bad constants\n"); return 2; }
    for (int i = 0; i < 9; i++) if (fscanf(f, "%lf", &c.Minv[i]) != 1) { fprintf(stderr, "bad Minv\n"); return 2; }
    double *rest[] = {&c.ml, &c.H, &c.Hs, &c.omega, &c.kappa, &c.x0, &c.y0};
    for (int i = 0; i < 7; i++) if (fscanf(f, "%lf", rest[i]) != 1) { fprintf(stderr, "bad tail\n"); return 2; }
    fclose(f);
    int nth = atoi(argv[2]), nk = atoi(argv[5]);
    double th0 = atof(argv[3]), th1 = atof(argv[4]), k0 = atof(argv[6]), k1 = atof(argv[7]);
    double duration = atof(argv[8]), dt = atof(argv[9]);
    long steps = lround(duration / dt);
    int n = nth * nk;
    double *out = malloc(sizeof(double) * 8 * (size_t)n);
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (int i = 0; i < nth; i++) {
        double thdeg = nth > 1 ? th0 + (th1 - th0) * i / (nth - 1) : th0;
        double th = thdeg * M_PI / 180.0, sn = sin(th), cs = cos(th);
        for (int j = 0; j < nk; j++) {
            double k = nk > 1 ? k0 + (k1 - k0) * j / (nk - 1) : k0;
            double s[6] = {c.x0, c.y0, 0, 0, 0, 0}, k1v[6], k2v[6], k3v[6], k4v[6], tmp[6];
            for (long st = 0; st < steps; st++) {
                rhs(&c, k, sn, cs, s, k1v);
                for (int q = 0; q < 6; q++) tmp[q] = s[q] + 0.5 * dt * k1v[q];
                rhs(&c, k, sn, cs, tmp, k2v);
                for (int q = 0; q < 6; q++) tmp[q] = s[q] + 0.5 * dt * k2v[q];
                rhs(&c, k, sn, cs, tmp, k3v);
                for (int q = 0; q < 6; q++) tmp[q] = s[q] + dt * k3v[q];
                rhs(&c, k, sn, cs, tmp, k4v);
                for (int q = 0; q < 6; q++) s[q] += dt / 6.0 * (k1v[q] + 2 * k2v[q] + 2 * k3v[q] + k4v[q]);
            }
            double *o = out + 8 * (i * nk + j);
            o[0] = thdeg; o[1] = k;
            for (int q = 0; q < 6; q++) o[2 + q] = s[q];
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("%.6f\n", (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec));
    for (int i = 0; i < n; i++) {
        double *o = out + 8 * i;
        printf("%.10g %.10g %.12g %.12g %.12g %.12g %.12g %.12g\n", o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7]);
    }
    free(out);
    return 0;
}
