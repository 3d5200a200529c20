
/* Discrete adjoint of the rollout of {{ step }}: the backward loop.

   The forward rollout ({{ step }}'s closed loop, rollout_loop.in.c) left the
   state after tick k in row k of xs (N x {{ nx }}); x0 is the state before
   tick 0. With {{ m }} scalar indices J_j, each linearised at the run into
   weights on the logs of every tick (wy: N x {{ ny }} x {{ m }}, column j
   holding dJ_j/d[tau, s, e, ee, tau_applied] of that tick) and on the
   states at the ticks (wx: N x {{ nx }} x {{ m }}, dJ_j/dx_k), this loop
   runs {{ vjp }} (lam_k = f_x^T lam_{k+1} + h_x^T wy_k, cbar_k = f_c^T
   lam_{k+1} + h_c^T wy_k) from the last tick to the first, lam_N = 0, and
   sums cbar: dJ/dc, {{ nc }} x {{ m }} (column-major), into cbar, and dJ/dx0,
   {{ nx }} x {{ m }}, into lam0. Each tick's blocks are column-major
   (index j slowest). Its cost is that of N vector-Jacobian products,
   whatever the number of constants. w and iw: {{ name }}_sz_w() reals and
   {{ name }}_sz_iw() integers of work space. Returns 0, or 1 if the
   product fails. */
int {{ name }}(const casadi_real* x0, const casadi_real* c, const casadi_real* ref,
               const casadi_real* noise, const casadi_real* m, const casadi_real* t, int N,
               const casadi_real* xs, const casadi_real* wy, const casadi_real* wx,
               casadi_real* cbar, casadi_real* lam0, casadi_real* w, casadi_int* iw) {
  const casadi_real* arg[{{ sz_arg }}];
  casadi_real* res[{{ sz_res }}];
  casadi_real lam[2][{{ nx * m }}];
  casadi_real cb[{{ nc * m }}];
  int k, i, cur = 0;
  for (i = 0; i < {{ nx * m }}; ++i) lam[0][i] = 0;
  for (i = 0; i < {{ nc * m }}; ++i) cbar[i] = 0;
  for (k = N - 1; k >= 0; --k) {
    arg[0] = k ? xs + (k - 1) * {{ nx }} : x0;
    arg[1] = c;
    arg[2] = ref + k * {{ 3 * n }};
    arg[3] = noise + k * {{ 2 * n }};
    arg[4] = m + k;
    arg[5] = t + k;
    arg[6] = lam[cur];
    arg[7] = wy + (long) k * {{ ny * m }};
    res[0] = lam[1 - cur];
    res[1] = cb;
    if ({{ vjp }}(arg, res, iw, w, 0)) return 1;
    cur = 1 - cur;
    /* x_k is also read by the indices directly (a limit margin on q). */
    for (i = 0; i < {{ nx * m }}; ++i) lam[cur][i] += wx[(long) k * {{ nx * m }} + i];
    for (i = 0; i < {{ nc * m }}; ++i) cbar[i] += cb[i];
  }
  for (i = 0; i < {{ nx * m }}; ++i) lam0[i] = lam[cur][i];
  return 0;
}

int {{ name }}_sz_w(void) { return {{ sz_w }}; }
int {{ name }}_sz_iw(void) { return {{ sz_iw }}; }
