{{ banner }}
/* {{ robot }}_api.c: the C functions users call, over the CasADi-generated ones.
 * Do not edit: run `mmgen generate`.
 * No malloc, no stdio, no global mutable state: work arrays live on the stack. */
#include "{{ robot }}.h"

#define {{ ROBOT }}_MAX1(x) ((x) > 0 ? (x) : 1)
{% for f in functions %}

int {{ f.wrapper }}({% for p in f.inputs %}const {{ robot }}_real *{{ p.name }}, {% endfor %}{% for p in f.outputs %}{{ robot }}_real *{{ p.name }}{{ ", " if not loop.last }}{% endfor %}) {
  const {{ robot }}_real *arg[{{ ROBOT }}_MAX1({{ ROBOT }}_{{ f.name|upper }}_SZ_ARG)] = { {% for p in f.inputs %}{{ p.name }}{{ ", " if not loop.last }}{% endfor %} };
  {{ robot }}_real *res[{{ ROBOT }}_MAX1({{ ROBOT }}_{{ f.name|upper }}_SZ_RES)] = { {% for p in f.outputs %}{{ p.name }}{{ ", " if not loop.last }}{% endfor %} };
  int iw[{{ ROBOT }}_MAX1({{ ROBOT }}_{{ f.name|upper }}_SZ_IW)];
  {{ robot }}_real w[{{ ROBOT }}_MAX1({{ ROBOT }}_{{ f.name|upper }}_SZ_W)];
  return {{ f.cname }}(arg, res, iw, w, 0);
}
{% endfor %}
