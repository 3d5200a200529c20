
/* B plant-only rollouts, {{ W }} at a time: the lane tick ({{ lanes }},
   mmgen/codegen/lanes.py) advances {{ W }} runs per call, each lane bitwise
   the scalar tick. The arrays are those of {{ scalar }}_batch: block b of x0
   ({{ nx }} values), p ({{ np }}), U and xs (N rows, row-major) belongs to
   run b. A group of fewer than {{ W }} runs at the end fills its empty lanes
   with its last run and drops their results. A lane whose state stops being
   finite only spoils its own run (the lanes do not mix); the caller checks
   the states. Returns 0, or 1 + the index of the first run of a group whose
   step failed. */
int {{ lanes }}(const double** arg, double** res);

int {{ name }}(int B, const double* x0, const double* U, const double* p, int N, double* xs) {
  /* Lane-minor buffers: entry j of lane l at j * {{ W }} + l. */
  double xa[{{ nx * W }}], xb[{{ nx * W }}], ul[{{ nv * W }}], pl[{{ np * W }}];
  const double* arg[3];
  double* res[1];
  double *xin, *xout, *tmp;
  int g, k, l, j, run[{{ W }}], real[{{ W }}];
  for (g = 0; g < B; g += {{ W }}) {
    for (l = 0; l < {{ W }}; ++l) {
      real[l] = g + l < B;
      run[l] = real[l] ? g + l : B - 1;
      for (j = 0; j < {{ nx }}; ++j) xa[j * {{ W }} + l] = x0[(long)run[l] * {{ nx }} + j];
      for (j = 0; j < {{ np }}; ++j) pl[j * {{ W }} + l] = p[(long)run[l] * {{ np }} + j];
    }
    xin = xa;
    xout = xb;
    for (k = 0; k < N; ++k) {
      for (l = 0; l < {{ W }}; ++l) {
        const long r = (long)run[l] * N + k;
        for (j = 0; j < {{ nv }}; ++j) ul[j * {{ W }} + l] = U[r * {{ nv }} + j];
      }
      arg[0] = xin; arg[1] = ul; arg[2] = pl;
      res[0] = xout;
      if ({{ lanes }}(arg, res)) return 1 + g;
      for (l = 0; l < {{ W }}; ++l) {
        const long r = (long)run[l] * N + k;
        if (!real[l]) continue;
        for (j = 0; j < {{ nx }}; ++j) xs[r * {{ nx }} + j] = xout[j * {{ W }} + l];
      }
      tmp = xin; xin = xout; xout = tmp;
    }
  }
  return 0;
}

int {{ name }}_lanes(void) { return {{ W }}; }
