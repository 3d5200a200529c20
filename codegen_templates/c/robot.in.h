{{ banner }}
/* {{ robot }}.h: C API of the {{ robot }} dynamics.
 *
 * Tools: casadi {{ versions.casadi }}, sympy {{ versions.sympy }}.
 * Robot description hash {{ spec_hash[:16] }}. Do not edit: run `mmgen generate`.
 *
 * Precision: {{ real }}. Parameters: {{ params_mode }}{% if params_mode == "baked" %} (constants in
 * the code; the p arguments are ignored and may be NULL){% endif %}.
 *
 * Conventions: vectors are plain arrays; matrices are column-major (CasADi's
 * layout; M and C of joint space are symmetric only for M). Units are SI: m,
 * rad, kg, N, N m, s. Every function is reentrant: no global mutable state,
 * no malloc, no stdio. Each returns 0 on success.
 *
 * Every function NAME has one C function {{ robot }}_NAME(inputs..., outputs...)
 * with work arrays on the stack, and CasADi's entry point {{ robot }}_NAME_casadi
 * (arg/res pointer arrays, caller-provided work) for callers that manage memory.
 */
#ifndef {{ ROBOT }}_H
#define {{ ROBOT }}_H

#ifdef __cplusplus
extern "C" {
#endif

typedef {{ real }} {{ robot }}_real;

/* Number of joints and of runtime parameters. */
#define {{ ROBOT }}_NQ {{ n }}
#define {{ ROBOT }}_NP {{ np }}

/* Joints, in the order of q (index, name, unit):
{% for name, unit in joints %}
 *   {{ loop.index0 }}  {{ name }}  [{{ unit }}]
{% endfor %}
 */
{% if params_mode == "inputs" %}

/* Layout of the parameter vector p: index macros (unit in the comment).
 * {{ ROBOT }}_DEFAULT_PARAMS initialises an array with the description's
 * values: static const {{ robot }}_real p[{{ ROBOT }}_NP] = {{ ROBOT }}_DEFAULT_PARAMS; */
{% for r in param_rows %}
#define {{ ROBOT }}_P_{{ r.macro }} {{ r.index }}  /* {{ r.name }} [{{ r.unit }}] */
{% endfor %}
#define {{ ROBOT }}_DEFAULT_PARAMS { \
{% for r in param_rows %}
  {{ r.default }}{{ "f" if real == "float" }}{{ "," if not loop.last }} \
{% endfor %}
}
{% endif %}
{% for f in functions %}

/* ------------------------------------------------------------------------
 * {{ f.name }}: {{ f.doc }}
{% for p in f.inputs %}
 *   in  {{ "%-6s"|format(p.name) }} {{ p.shape[0] }}x{{ p.shape[1] }}  {{ p.doc }} [{{ p.unit }}]
{% endfor %}
{% for p in f.outputs %}
 *   out {{ "%-6s"|format(p.name) }} {{ p.shape[0] }}x{{ p.shape[1] }}  {{ p.doc }} [{{ p.unit }}]
{% endfor %}
 */
#define {{ ROBOT }}_{{ f.name|upper }}_SZ_ARG {{ f.sz_arg }}
#define {{ ROBOT }}_{{ f.name|upper }}_SZ_RES {{ f.sz_res }}
#define {{ ROBOT }}_{{ f.name|upper }}_SZ_IW {{ f.sz_iw }}
#define {{ ROBOT }}_{{ f.name|upper }}_SZ_W {{ f.sz_w }}
int {{ f.cname }}(const {{ robot }}_real** arg, {{ robot }}_real** res, int* iw, {{ robot }}_real* w, int mem);
int {{ f.wrapper }}({% for p in f.inputs %}const {{ robot }}_real *{{ p.name }}, {% endfor %}{% for p in f.outputs %}{{ robot }}_real *{{ p.name }}{{ ", " if not loop.last }}{% endfor %});
{% endfor %}

/* Deprecated names (before mmgen 0.2), kept for one release. */
{% for f in functions %}
{% for a in f.aliases %}
#define {{ a }} {{ f.wrapper }}
{% endfor %}
{% endfor %}

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* {{ ROBOT }}_H */
