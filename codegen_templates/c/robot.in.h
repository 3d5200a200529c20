{% macro unit(u) %}{{ u if u.startswith("[") else "[" ~ u ~ "]" }}{% endmacro %}
{% macro port_line(dir, p, f) %}
 *   {{ dir }} {{ "%-6s"|format(p.name) }} {{ "%-13s"|format(p.shape[0] ~ "x" ~ p.shape[1] ~ ((" (" ~ f.dims[p.name] ~ ")") if f.dims[p.name] else "")) }} {{ p.doc }} {{ unit(p.unit) }}
{% endmacro %}
{% macro bytes(nptr, nint, nreal, slack=0) %}{{ nptr * 8 + nint * 4 + nreal * real_bytes + slack }} bytes with 8-byte pointers, {{ nptr * 4 + nint * 4 + nreal * real_bytes + slack }} with 4-byte ones{% endmacro %}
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
 *
{% if nq == nv %}
 * Sizes: in the shapes below, NQ stands for {{ ROBOT }}_NQ (joints: q, qd, qdd
 * and tau have NQ entries), NP for {{ ROBOT }}_NP (entries of p{{ "; 0 in baked mode" if params_mode == "baked" }})
{% else %}
 * Sizes: in the shapes below, NQ stands for {{ ROBOT }}_NQ (entries of the
 * configuration q: a quaternion has 4, a planar joint's angle 2 as cos, sin),
 * NV for {{ ROBOT }}_NV (entries of the velocity qd, of qdd and tau: M is NV x NV,
 * Jacobians 6 x NV), NP for {{ ROBOT }}_NP (entries of p{{ "; 0 in baked mode" if params_mode == "baked" }})
{% endif %}
 * and CTRL_NGAIN for {{ ROBOT }}_CTRL_NGAIN (entries of a controller's gain vector,
 * laid out by the {{ ROBOT }}_CTRL_GAIN_* offsets).
 *
 * Memory, for every function NAME (the byte counts are sizeof expressions: usable
 * in array sizes and static assertions, not in #if):
 *   {{ ROBOT }}_NAME_STACK_BYTES  stack one call of {{ robot }}_NAME needs at most: its
 *     own arrays, every intermediate of the generated code held in memory, and
 *     {{ ROBOT }}_STACK_SLACK_BYTES for frames and saved registers (libm's own
 *     frames, for sin, cos, exp and tanh, not included). Compilers keep most
 *     intermediates in registers, so the real use is lower; mmgen's tests check
 *     the bound with gcc -fstack-usage from -O0 to -Os.
 *   {{ ROBOT }}_NAME_SZ_ARG, _SZ_RES, _SZ_IW, _SZ_W  what a caller of
 *     {{ robot }}_NAME_casadi provides: pointers in arg and res, ints in iw and
 *     reals in w (as the generated file's own NAME_casadi_work() reports; its
 *     intermediates are local variables, so it needs no w), and
 *     {{ ROBOT }}_NAME_WORK_BYTES the same in bytes (NAME_casadi_work_bytes()).
 */
#ifndef {{ ROBOT }}_H
#define {{ ROBOT }}_H

#ifdef __cplusplus
extern "C" {
#endif

typedef {{ real }} {{ robot }}_real;

{% if nq == nv %}
/* Number of joints and of runtime parameters. */
#define {{ ROBOT }}_NQ {{ n }}
{% else %}
/* Sizes of q (configuration, Pinocchio's nq) and of qd, qdd, tau (velocity, Pinocchio's nv),
 * and the number of runtime parameters. */
#define {{ ROBOT }}_NQ {{ nq }}
#define {{ ROBOT }}_NV {{ nv }}
{% endif %}
#define {{ ROBOT }}_NP {{ np }}

/* Added to every _STACK_BYTES bound: return addresses, saved registers, spill slots
 * (gcc -O0 on x86-64 uses less than half of it; the rest is a margin). */
#define {{ ROBOT }}_STACK_SLACK_BYTES {{ stack_slack }}

{% if nq == nv %}
/* Joints, in the order of q (index, name, unit):
{% for name, u in joints %}
 *   {{ loop.index0 }}  {{ name }}  [{{ u }}]
{% endfor %}
 */
{% else %}
/* Entries of q (index, name: joint[k] for a joint of several coordinates, Pinocchio's layout:
 * a free-flyer is x, y, z, qx, qy, qz, qw; a spherical joint qx, qy, qz, qw; a planar one x, y, cos, sin):
{% for name in q_names %}
 *   {{ loop.index0 }}  {{ name }}
{% endfor %}
 * Entries of qd, qdd and tau (index, name, unit of the position they are the rate of; a free-flyer's
 * velocity is linear then angular, in its own frame):
{% for name, u in v_entries %}
 *   {{ loop.index0 }}  {{ name }}  [{{ u }}]
{% endfor %}
 */
{% endif %}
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
{% set F = ROBOT ~ "_" ~ f.name|upper %}
{% set copy = f.gains.casadi_size if (f.gains and f.gains.derived) else 0 %}
{% set nptr = [f.sz_arg, 1]|max + [f.sz_res, 1]|max %}
{% set nint = [f.sz_iw, 1]|max %}
{% set nreal = [f.sz_w, 1]|max + copy + f.locals %}

/* ------------------------------------------------------------------------
 * {{ f.name }}: {{ f.doc }}
{% for p in f.inputs %}
{{ port_line("in ", p, f) -}}
{% endfor %}
{% for p in f.outputs %}
{{ port_line("out", p, f) -}}
{% endfor %}
{% if f.gains %}
{% set G = F ~ "_GAIN_" %}
 *
 * Gains: {{ F }}_NGAIN reals; {{ G }}X is the offset of part X, and
 * joint i's entry of a per-joint part X is gains[{{ G }}X + i].
 * {{ F }}_DEFAULT_GAINS initialises an array with the gains of mmgen's
 * scenario "paper" ({{ f.gains.describe_defaults() }}):
 *   static const {{ robot }}_real gains[{{ F }}_NGAIN] = {{ F }}_DEFAULT_GAINS;
{% if f.gains.derived %}
 * The law also uses {% for d in f.gains.derived %}{{ d.doc }}{{ ", " if not loop.last }}{% endfor %}: {{ f.wrapper }} computes it from the gains,
 * and {{ f.cname }} takes the {{ F }}_CASADI_NGAIN reals of mmgen's
 * registry, these gains followed by it at the {{ F }}_CASADI_GAIN_* offsets.
{% endif %}
 */
#define {{ F }}_NGAIN {{ f.gains.size }}
{% for p in f.gains.parts %}
#define {{ G }}{{ p.macro }} {{ p.offset }}  /* {{ p.size }} {{ "entries" if p.size > 1 else "entry" }}: {{ p.doc }} {{ unit(p.unit) }} */
{% endfor %}
#define {{ F }}_DEFAULT_GAINS { \
{% for p in f.gains.parts %}
  /* {{ "p/q" if p.name == "ratio" else p.name }} */ {% for x in f.gains.defaults[p.offset:p.offset + p.size] %}{{ x|float }}{{ "f" if real == "float" }}{{ ", " if not loop.last }}{% endfor %}{{ "," if not loop.last }} \
{% endfor %}
}
{% if f.gains.derived %}
#define {{ F }}_CASADI_NGAIN {{ f.gains.casadi_size }}
{% for d in f.gains.derived %}
#define {{ F }}_CASADI_GAIN_{{ d.macro }} {{ d.offset }}  /* {{ d.doc }}, computed by {{ f.wrapper }} {{ unit(d.unit) }} */
{% endfor %}
{% endif %}
{% else %}
 */
{% endif %}
#define {{ F }}_SZ_ARG {{ f.sz_arg }}
#define {{ F }}_SZ_RES {{ f.sz_res }}
#define {{ F }}_SZ_IW {{ f.sz_iw }}
#define {{ F }}_SZ_W {{ f.sz_w }}
/* Work of {{ f.cname }}: {{ bytes(f.sz_arg + f.sz_res, f.sz_iw, f.sz_w) }}. */
#define {{ F }}_WORK_BYTES \
  ({{ F }}_SZ_ARG * sizeof(const {{ robot }}_real *) + {{ F }}_SZ_RES * sizeof({{ robot }}_real *) \
   + {{ F }}_SZ_IW * sizeof(int) + {{ F }}_SZ_W * sizeof({{ robot }}_real))
/* Stack of {{ f.wrapper }} (arg, res, iw, w{{ ", " ~ copy ~ " gains for " ~ f.cname if copy }} and {{ f.locals }} intermediates):
 * at most {{ bytes(nptr, nint, nreal, stack_slack) }}. */
#define {{ F }}_STACK_BYTES \
  ({{ nptr }} * sizeof({{ robot }}_real *) + {{ nint }} * sizeof(int) + {{ nreal }} * sizeof({{ robot }}_real) \
   + {{ ROBOT }}_STACK_SLACK_BYTES)
int {{ f.cname }}(const {{ robot }}_real** arg, {{ robot }}_real** res, int* iw, {{ robot }}_real* w, int mem);
int {{ f.wrapper }}({% for p in f.inputs %}const {{ robot }}_real *{{ p.name }}, {% endfor %}{% for p in f.outputs %}{{ robot }}_real *{{ p.name }}{{ ", " if not loop.last }}{% endfor %});
{% if f.name == "friction" and fd_with_friction %}
{% set fd = functions|selectattr("name", "equalto", "fd")|first %}

/* ------------------------------------------------------------------------
 * fd_with_friction: Forward dynamics with the joint friction of mmgen's simulated plant,
 * qdd = M^-1 (tau - C qd - g - tau_f(qd)), tau_f as {{ robot }}_friction computes it
 * ({{ robot }}_fd leaves friction out, for callers that model it themselves).
 * A helper over {{ robot }}_friction and {{ robot }}_fd: no _casadi entry point, no work.
{% for p in fd.inputs %}
{{ port_line("in ", p, fd) -}}
{% endfor %}
{% for p in fd.outputs %}
{{ port_line("out", p, fd) -}}
{% endfor %}
 */
/* Stack of {{ robot }}_fd_with_friction: tau - tau_f ({{ ROBOT }}_{{ NVEC }} reals), then the larger of the two calls. */
#define {{ ROBOT }}_FD_WITH_FRICTION_STACK_BYTES \
  ({{ ROBOT }}_{{ NVEC }} * sizeof({{ robot }}_real) + {{ ROBOT }}_STACK_SLACK_BYTES \
   + ({{ ROBOT }}_FD_STACK_BYTES > {{ ROBOT }}_FRICTION_STACK_BYTES \
      ? {{ ROBOT }}_FD_STACK_BYTES : {{ ROBOT }}_FRICTION_STACK_BYTES))
int {{ robot }}_fd_with_friction({% for p in fd.inputs %}const {{ robot }}_real *{{ p.name }}, {% endfor %}{% for p in fd.outputs %}{{ robot }}_real *{{ p.name }}{{ ", " if not loop.last }}{% endfor %});
{% endif %}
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
