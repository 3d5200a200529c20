
/* B closed-loop rollouts of {{ step }}, {{ W }} at a time: the lane step
   ({{ lanes }}, mmgen/codegen/lanes.py) advances {{ W }} runs per call, so
   one instruction stream serves {{ W }} rollouts. The arrays are those of
   the scalar batch ({{ scalar }}_batch): block b of x0 ({{ nx }} values),
   c ({{ nc }}) and of every per-tick array (N rows, row-major) belongs to
   run b; t (N) is shared. A group of fewer than {{ W }} runs at the end
   fills its empty lanes with its last run and drops their results.

   Divergence is checked here, tick by tick and lane by lane, with the rule
   of mmgen.sim.rollout.check_divergence: a state is bad when an entry is
   not finite, |q| > {{ state_bound }} or |qd| > {{ velocity_bound }}.
   diverged[b] is -1, or the first tick whose new state is bad; that tick's
   rows are written, the later ones are not, and the lane then steps from
   its run's x0 on every tick (as padding lanes do), so that huge numbers
   cannot slow the lanes that go on. A group stops when all its runs have
   diverged. Returns 0, or 1 + the index
   of the first run of a group whose step failed. */
#include <math.h>

int {{ lanes }}(const double** arg, double** res);

static int {{ name }}_bad(const double* x) {
  int j;
  for (j = 0; j < {{ nx }}; ++j) if (!isfinite(x[j])) return 1;
  for (j = 0; j < {{ n }}; ++j) if (fabs(x[j]) > {{ state_bound }}) return 1;
  for (j = {{ n }}; j < {{ 2 * n }}; ++j) if (fabs(x[j]) > {{ velocity_bound }}) return 1;
  return 0;
}

int {{ name }}(int B, const double* x0, const double* c, const double* ref, const double* noise,
               const double* m, const double* t, int N, double* xs, double* tau, double* s, double* e,
               double* ee, double* tau_applied, int* diverged) {
  /* Lane-minor buffers: entry j of lane l at j * {{ W }} + l. */
  double xa[{{ nx * W }}], xb[{{ nx * W }}], cl[{{ nc * W }}], rl[{{ 3 * n * W }}], nl[{{ 2 * n * W }}];
  double ml[{{ W }}], tl[{{ W }}], taul[{{ n * W }}], sl[{{ n * W }}], el[{{ n * W }}], eel[{{ 3 * W }}];
  double tal[{{ n * W }}], row[{{ nx }}];
  const double* arg[6];
  double* res[6];
  double *xin, *xout, *tmp;
  int g, k, l, j, live, run[{{ W }}], real[{{ W }}], stop[{{ W }}];
  for (g = 0; g < B; g += {{ W }}) {
    for (l = 0; l < {{ W }}; ++l) {
      real[l] = g + l < B;
      run[l] = real[l] ? g + l : B - 1;
      stop[l] = !real[l];
      if (real[l]) diverged[run[l]] = -1;
      for (j = 0; j < {{ nx }}; ++j) xa[j * {{ W }} + l] = x0[run[l] * {{ nx }} + j];
      for (j = 0; j < {{ nc }}; ++j) cl[j * {{ W }} + l] = c[run[l] * {{ nc }} + j];
    }
    xin = xa;
    xout = xb;
    for (k = 0; k < N; ++k) {
      for (l = 0; l < {{ W }}; ++l) {
        const long r = (long)run[l] * N + k;
        /* A stopped lane (diverged, or padding) steps from its run's x0 on every tick: bounded numbers, which
           keep libm's fast paths for the lanes that go on. */
        if (stop[l]) for (j = 0; j < {{ nx }}; ++j) xin[j * {{ W }} + l] = x0[run[l] * {{ nx }} + j];
        for (j = 0; j < {{ 3 * n }}; ++j) rl[j * {{ W }} + l] = ref[r * {{ 3 * n }} + j];
        for (j = 0; j < {{ 2 * n }}; ++j) nl[j * {{ W }} + l] = noise[r * {{ 2 * n }} + j];
        ml[l] = m[r];
        tl[l] = t[k];
      }
      arg[0] = xin; arg[1] = cl; arg[2] = rl; arg[3] = nl; arg[4] = ml; arg[5] = tl;
      res[0] = xout; res[1] = taul; res[2] = sl; res[3] = el; res[4] = eel; res[5] = tal;
      if ({{ lanes }}(arg, res)) return 1 + g;
      live = 0;
      for (l = 0; l < {{ W }}; ++l) {
        long r;
        if (stop[l]) continue;
        r = (long)run[l] * N + k;
        for (j = 0; j < {{ nx }}; ++j) row[j] = xs[r * {{ nx }} + j] = xout[j * {{ W }} + l];
        for (j = 0; j < {{ n }}; ++j) {
          tau[r * {{ n }} + j] = taul[j * {{ W }} + l];
          s[r * {{ n }} + j] = sl[j * {{ W }} + l];
          e[r * {{ n }} + j] = el[j * {{ W }} + l];
          tau_applied[r * {{ n }} + j] = tal[j * {{ W }} + l];
        }
        for (j = 0; j < 3; ++j) ee[r * 3 + j] = eel[j * {{ W }} + l];
        if ({{ name }}_bad(row)) {
          diverged[run[l]] = k;
          stop[l] = 1;
        } else {
          live = 1;
        }
      }
      if (!live) break;
      tmp = xin; xin = xout; xout = tmp;
    }
  }
  return 0;
}

int {{ name }}_lanes(void) { return {{ W }}; }
