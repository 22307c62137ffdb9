# The figures of one run (one law): called by pam-report as
#   gnuplot -c run.gp SUMMARY TRACE PREFIX LABEL ITERATION B_S J_SUB PAPER_FIGS LAW
# SUMMARY is a summary.csv, TRACE an iteration_K.csv ('' = none: only the per-iteration figures),
# PREFIX the output path without '-<figure>.png', J_SUB 'φ' (s_φ) or 'η' (s_η, fixed-layer), and
# PAPER_FIGS the paper's figure numbers of angle, velocity, e1, e2, control and J ('-' = none),
# LAW the law's name (blf, unconstrained, fixed-layer, pd-ilc; anything else: not known).
summary = ARG1
trace = ARG2
prefix = ARG3
label = ARG4
iter = ARG5
bs = real(ARG6)
jsub = ARG7
jsym = 's_' . jsub
paper = ARG8
law = ARG9
load 'common.gp'   # pam-report runs gnuplot in this folder
set rmargin 12     # room for the short keys of the time plots; a single curve has none

cf(i) = word(paper, i) eq '-' ? '' : sprintf(' (cf. paper Fig. %s)', word(paper, i))
at = sprintf('iteration %s, %s', iter, label)

if (trace ne '') {
  # Figs. 2 and 9: the angle and its reference.
  set output prefix . '-angle.png'
  set title 'Angle x_1 and reference x_{1,d}, ' . at . cf(1)
  set ylabel 'angle [rad]'
  plot trace using 't':'x1' title 'x_1' with lines lt 1 lw 2.5, \
       '' using 't':'x1d' title 'x_{1,d}' with lines lt 9

  # Figs. 3 and 10: the velocity and its reference.
  set output prefix . '-velocity.png'
  set title 'Angular velocity x_2 and reference x_{2,d}, ' . at . cf(2)
  set ylabel 'angular velocity [rad/s]'
  plot trace using 't':'x2' title 'x_2' with lines lt 1 lw 2.5, \
       '' using 't':'x2d' title 'x_{2,d}' with lines lt 9

  # Figs. 4 and 5: the errors, and their size on a log scale (the start error decays as in (58)).
  do for [e in 'e1 e2'] {
    n = e eq 'e1' ? 3 : 4
    sym = e eq 'e1' ? 'e_1' : 'e_2'
    set output prefix . '-' . e . '.png'
    set multiplot layout 2,1 title (e eq 'e1' ? 'Angle error e_1 = x_1 - x_{1,d}, ' : \
        'Velocity error e_2 = x_2 - x_{2,d}, ') . at . cf(n)
    set ylabel sym . (e eq 'e1' ? ' [rad]' : ' [rad/s]')
    set title sym
    set key off
    plot trace using 't':e with lines lt 1
    set title '|' . sym . '| on a log scale'
    set ylabel '|' . sym . (e eq 'e1' ? '| [rad]' : '| [rad/s]')
    set logscale y
    set format y '10^{%T}'
    plot trace using 't':(abs(column(e)) > 0 ? abs(column(e)) : NaN) with lines lt 1
    set key on
    unset logscale y
    set format y '% h'
    unset multiplot
  }

  # Fig. 6: the control input (22) and the valve voltages (1).
  set output prefix . '-control.png'
  set multiplot layout 2,1 title 'Control input and valve voltages, ' . at . cf(5)
  eq(b, u, f) = law eq 'blf' ? b : law eq 'unconstrained' ? u : law eq 'fixed-layer' ? f : ''
  set title 'control input u = u_1 + u_2' . eq(' (22)', ' (59)', ' (66)') . ' and ' . \
      (law eq 'pd-ilc' ? 'its current-iteration feedback u_2' : 'u_2' . eq(' (24)', ' (61)', ' (68)'))
  set ylabel 'u [V]'
  plot trace using 't':'u' title 'u' with lines lt 1, \
       '' using 't':'u2' title 'u_2' with lines lt 2 lw 1
  set title 'valve voltages u_l = u_o + α_u u, u_r = u_o - α_u u (after the valve clamp)'
  set ylabel 'voltage [V]'
  plot trace using 't':'u_l' title 'u_l' with lines lt 1, \
       '' using 't':'u_r' title 'u_r' with lines lt 2
  unset multiplot

  # The constrained filtering error and the barrier band (15).
  set output prefix . '-s_phi.png'
  jdef = jsub eq 'η' ? 's_η = s - η sat(s/η)' : 's_φ = s - φ sat(s/φ) (12)'
  set multiplot layout 2,1 title sprintf('Filtering error s and %s, band ±b_s = ±%g, ', jdef, bs) . at
  set title sprintf('s = λ e_1 + e_2 and %s', jsym)
  set ylabel 'filtering error [rad/s]'
  plot trace using 't':'s' title 's' with lines lt 2 lw 1, \
       '' using 't':'s_phi' title jsym with lines lt 1 lw 2, \
       bs title '±b_s' with lines lt 10, -bs notitle with lines lt 10
  set title sprintf('%s alone (zoomed)', jsym)
  set ylabel sprintf('%s [rad/s]', jsym)
  set key off
  plot trace using 't':'s_phi' with lines lt 1
  set key on
  unset multiplot
}

# Per iteration: Figs. 7, 8 and 11 (J), and the tracking error.
set rmargin -1
set xlabel 'iteration k'
stats summary using 'iteration' nooutput
set xrange [0.5:STATS_max + 0.5]
# A tic and a point per iteration for a short run; lines and automatic tics for a long one.
many = STATS_max > 40
if (many) { set xtics autofreq; set mxtics default } else { set xtics 1; set mxtics 1 }
sty = many ? 'lines' : 'linespoints'
set logscale y
set format y '10^{%T}'
set key top right

set output prefix . '-J.png'
set title sprintf('J_k = max_t |s_{%s,k}(t)| per iteration, %s', jsub, label) . cf(6)
set ylabel sprintf('J_k = max_t |%s| [rad/s]', jsym)
# A diverged iteration (pam-sim exit 3) has J = inf: marked above the finite ones.
finite(c) = strcol(c) eq 'inf' || strcol(c) eq 'nan' ? NaN : column(c)
stats summary using (finite('J')) nooutput
top = 3 * (STATS_max > bs ? STATS_max : bs)
stats summary using (strcol('J') eq 'inf' ? 1 : 0) nooutput
if (STATS_sum > 0) {
  plot summary using 'iteration':(finite('J')) title 'J_k' with @sty lt 1 pt 7 ps 1.2, \
       bs title sprintf('b_s = %g', bs) with lines lt 10, \
       '' using 'iteration':(strcol('J') eq 'inf' ? top : NaN) title 'diverged (J = ∞)' with points lt 2 pt 3 ps 2.5
} else {
  plot summary using 'iteration':'J' title 'J_k' with @sty lt 1 pt 7 ps 1.2, \
       bs title sprintf('b_s = %g', bs) with lines lt 10
}

set output prefix . '-tracking.png'
set title 'Tracking error per iteration, ' . label
set ylabel 'angle error [rad]'
plot summary using 'iteration':'max_abs_e1' title 'max_t |e_1|' with @sty lt 2 pt 5, \
     '' using 'iteration':'rms_e1' title 'rms e_1' with @sty lt 3 pt 9, \
     '' using 'iteration':'max_abs_e1_after_2s' title 'max_{t ≥ 2 s} |e_1|' with @sty lt 1 pt 7
