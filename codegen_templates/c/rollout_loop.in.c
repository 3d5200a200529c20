
/* Closed-loop rollout of {{ step }}: N controller ticks in one call. The
   constants (parameter vectors, gains, environment, limits) are passed once
   and the state of tick k is read from row k - 1 of xs, so nothing is copied
   per tick. Rows are row-major: xs (N x {{ nx }}), tau, s, e, tau_applied
   (N x {{ n }}), ee (N x 3); ref (N x {{ 3 * n }}), noise (N x {{ 2 * n }}),
   m and t (N). w and iw: {{ name }}_sz_w() reals and {{ name }}_sz_iw()
   integers of work space. Returns 0, or 1 if the step fails. */
int {{ name }}(const casadi_real* x0, const casadi_real* c, const casadi_real* ref,
               const casadi_real* noise, const casadi_real* m, const casadi_real* t, int N,
               casadi_real* xs, casadi_real* tau, casadi_real* s, casadi_real* e, casadi_real* ee,
               casadi_real* tau_applied, casadi_real* w, casadi_int* iw) {
  const casadi_real* arg[{{ sz_arg }}];
  casadi_real* res[{{ sz_res }}];
  int k;
  for (k = 0; k < N; ++k) {
    arg[0] = k ? xs + (k - 1) * {{ nx }} : x0;
    arg[1] = c;
    arg[2] = ref + k * {{ 3 * n }};
    arg[3] = noise + k * {{ 2 * n }};
    arg[4] = m + k;
    arg[5] = t + k;
    res[0] = xs + k * {{ nx }};
    res[1] = tau + k * {{ n }};
    res[2] = s + k * {{ n }};
    res[3] = e + k * {{ n }};
    res[4] = ee + k * 3;
    res[5] = tau_applied + k * {{ n }};
    if ({{ step }}(arg, res, iw, w, 0)) return 1;
  }
  return 0;
}

int {{ name }}_sz_w(void) { return {{ sz_w }}; }
int {{ name }}_sz_iw(void) { return {{ sz_iw }}; }

/* B rollouts in one call, one after the other, sharing t: every other array
   holds B blocks, block b of x0 and c ({{ nx }} and nc values) and of each
   per-tick array (N rows) belonging to rollout b. Returns 0, or 1 + the
   index of the first rollout whose step failed. */
int {{ name }}_batch(int B, int nc, const casadi_real* x0, const casadi_real* c, const casadi_real* ref,
                     const casadi_real* noise, const casadi_real* m, const casadi_real* t, int N,
                     casadi_real* xs, casadi_real* tau, casadi_real* s, casadi_real* e, casadi_real* ee,
                     casadi_real* tau_applied, casadi_real* w, casadi_int* iw) {
  int b;
  for (b = 0; b < B; ++b) {
    const long r = (long)b * N;  /* B N nx exceeds an int's range in big batches */
    if ({{ name }}(x0 + (long)b * {{ nx }}, c + (long)b * nc, ref + r * {{ 3 * n }}, noise + r * {{ 2 * n }},
                   m + r, t, N, xs + r * {{ nx }}, tau + r * {{ n }}, s + r * {{ n }},
                   e + r * {{ n }}, ee + r * 3, tau_applied + r * {{ n }}, w, iw)) return 1 + b;
  }
  return 0;
}
