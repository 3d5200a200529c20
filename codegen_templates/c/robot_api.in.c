{{ banner }}
/* {{ robot }}_api.c: the C functions users call, over the CasADi-generated ones.
 * Do not edit: run `mmgen generate`.
 * No malloc, no stdio, no global mutable state: work arrays live on the stack. */
#include "{{ robot }}.h"

#define {{ ROBOT }}_MAX1(x) ((x) > 0 ? (x) : 1)
{% for f in functions %}
{% set F = ROBOT ~ "_" ~ f.name|upper %}
{% set derived = f.gains and f.gains.derived %}

int {{ f.wrapper }}({% for p in f.inputs %}const {{ robot }}_real *{{ p.name }}, {% endfor %}{% for p in f.outputs %}{{ robot }}_real *{{ p.name }}{{ ", " if not loop.last }}{% endfor %}) {
{% if derived %}
  {{ robot }}_real gains_casadi[{{ F }}_CASADI_NGAIN];
{% endif %}
  const {{ robot }}_real *arg[{{ ROBOT }}_MAX1({{ F }}_SZ_ARG)] = { {% for p in f.inputs %}{{ "gains_casadi" if (derived and p.name == "gains") else p.name }}{{ ", " if not loop.last }}{% endfor %} };
  {{ robot }}_real *res[{{ ROBOT }}_MAX1({{ F }}_SZ_RES)] = { {% for p in f.outputs %}{{ p.name }}{{ ", " if not loop.last }}{% endfor %} };
  int iw[{{ ROBOT }}_MAX1({{ F }}_SZ_IW)];
  {{ robot }}_real w[{{ ROBOT }}_MAX1({{ F }}_SZ_W)];
{% if derived %}
  int i;
  for (i = 0; i < {{ F }}_NGAIN; ++i) gains_casadi[i] = gains[i];
{% for d in f.gains.derived %}
  gains_casadi[{{ F }}_CASADI_GAIN_{{ d.macro }}] = ({{ robot }}_real)1 / gains[{{ F }}_GAIN_{{ d.reciprocal_of|upper }}];
{% endfor %}
{% endif %}
  return {{ f.cname }}(arg, res, iw, w, 0);
}
{% if f.name == "friction" and fd_with_friction %}

int {{ robot }}_fd_with_friction(const {{ robot }}_real *q, const {{ robot }}_real *qd, const {{ robot }}_real *tau, const {{ robot }}_real *p, {{ robot }}_real *qdd) {
  {{ robot }}_real tau_net[{{ ROBOT }}_{{ NVEC }}];  /* tau_f first, then tau - tau_f */
  int i, status = {{ robot }}_friction(qd, p, tau_net);
  if (status != 0) return status;
  for (i = 0; i < {{ ROBOT }}_{{ NVEC }}; ++i) tau_net[i] = tau[i] - tau_net[i];
  return {{ robot }}_fd(q, qd, tau_net, p, qdd);
}
{% endif %}
{% endfor %}
