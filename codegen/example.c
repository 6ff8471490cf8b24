/* example.c -- local dexterity indices of the paper's Table 2 point 60 at the workspace centre.
 *
 * Build and run:  make && ./example
 * Prints 1/k_J (kinematic) and 1/k_M (dynamic) at (x, y, z) = (0, 0, 0.30) m with zero rotation,
 * the joint angle theta_1 and the mass-matrix entry M(0, 0) there from the full-matrix function
 * hexa_eval_local, then the global indices eta_J, eta_M on the paper's 3x3x3 grid.
 */
#include <math.h>
#include <stdio.h>
#include "hexa_batch.h"

int main(void) {
    const double deg = 3.14159265358979323846 / 180.0;
    /* r_B, r_P, theta_P [rad], l1, l2, density, link radius, platform thickness */
    const double design[HEXA_NPARAM] = {0.1912, 0.1498, 119.9891 * deg, 0.2500, 0.4162, 2700.0, 0.01, 0.01};
    const double pose[6] = {0.0, 0.0, 0.30, 0.0, 0.0, 0.0};
    double out[HEXA_POSE_NOUT];
    if (hexa_eval_poses(1, design, 1, pose, out) != 0) return 1;
    printf("inv_kJ %.15g\n", out[0]);
    printf("inv_kM %.15g\n", out[1]);
    printf("reachable %d\n", (int)out[2]);

    /* every matrix at that pose: ask only for the fields wanted, leave the others NULL */
    double theta[6], M[36], inv_kJ;
    unsigned char reachable, singular;
    hexa_local_out lo = {0};
    lo.theta = theta; lo.M = M; lo.inv_kJ = &inv_kJ; lo.reachable = &reachable; lo.singular = &singular;
    if (hexa_eval_local(design, 1, pose, &lo) != 0) return 1;
    printf("theta_1 %.15g\n", theta[0]);
    printf("M_00 %.15g\n", M[0]);
    printf("singular %d\n", (int)singular);

    double grid[27 * 6], w[27], g[HEXA_GLOBAL_NOUT];
    int i, j, k, n = 0;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            for (k = 0; k < 3; ++k, ++n) {
                double *q = grid + 6 * n;
                q[0] = -0.05 + 0.05 * i; q[1] = -0.05 + 0.05 * j; q[2] = 0.25 + 0.05 * k;
                q[3] = q[4] = q[5] = 0.0;
                w[n] = 1.0 / 27.0;
            }
    if (hexa_eval_global(1, design, 27, grid, w, NULL, g) != 0) return 1;
    printf("eta_J %.15g\n", g[0]);
    printf("eta_M %.15g\n", g[1]);
    return isfinite(out[0]) && isfinite(g[0]) ? 0 : 1;
}
