
/* Plant-only rollouts of {{ tick }}: x_next = tick(x, tau, p), x = (q, v),
   {{ nx }} values, tau {{ nv }}, p {{ np }}. Arrays are row-major: U (N x {{ nv }})
   holds the torque of each period, xs (N x {{ nx }}) receives the state after
   it, and the state of tick k is read from row k - 1 of xs (x0 for k = 0), so
   nothing is copied per tick. w and iw: {{ name }}_sz_w() reals and
   {{ name }}_sz_iw() integers of work space. Returns 0, or 1 if the step fails. */
int {{ name }}(const casadi_real* x0, const casadi_real* U, const casadi_real* p, int N, casadi_real* xs,
               casadi_real* w, casadi_int* iw) {
  const casadi_real* arg[{{ sz_arg }}];
  casadi_real* res[{{ sz_res }}];
  int k;
  for (k = 0; k < N; ++k) {
    arg[0] = k ? xs + (long)(k - 1) * {{ nx }} : x0;
    arg[1] = U + (long)k * {{ nv }};
    arg[2] = p;
    res[0] = xs + (long)k * {{ nx }};
    if ({{ tick }}(arg, res, iw, w, 0)) return 1;
  }
  return 0;
}

int {{ name }}_sz_w(void) { return {{ sz_w }}; }
int {{ name }}_sz_iw(void) { return {{ sz_iw }}; }

/* B rollouts, one after the other: block b of x0 ({{ nx }} values), p
   ({{ np }}), U (N rows) and xs (N rows) belongs to run b. Returns 0, or
   1 + the index of the first run whose step failed. */
int {{ name }}_batch(int B, const casadi_real* x0, const casadi_real* U, const casadi_real* p, int N,
                     casadi_real* xs, casadi_real* w, casadi_int* iw) {
  int b;
  for (b = 0; b < B; ++b) {
    const long r = (long)b * N;  /* B N nx exceeds an int's range in big batches */
    if ({{ name }}(x0 + (long)b * {{ nx }}, U + r * {{ nv }}, p + (long)b * {{ np }}, N, xs + r * {{ nx }}, w, iw))
      return 1 + b;
  }
  return 0;
}
