# The laws side by side: called by pam-report (in this folder) as
#   gnuplot -c compare.gp OUT_DIR B_S N WORK
# with the runs' files at WORK/<i>-summary.csv and WORK/<i>-trace.csv (i = 1..N, the trace absent
# when a run has none), their labels, one a word, in WORK/labels, the iteration of each trace in
# WORK/iters and the numbers of the runs with a trace in WORK/traced.
out = ARG1
bs = real(ARG2)
n = int(ARG3)
load 'common.gp'
set rmargin 24   # room for the laws' names in the keys

w = ARG4 . '/'
labels = system('cat ' . w . 'labels')
label(i) = word(labels, i)
iters = system('cat ' . w . 'iters')
traced_label(i) = label(i) . ', k = ' . word(iters, i)
summary(i) = sprintf('%s%d-summary.csv', w, i)
trace(i) = sprintf('%s%d-trace.csv', w, i)
traced = system('cat ' . w . 'traced')
# The time plots draw the runs last to first so that the main run lies on top (the key keeps the order).
nt = words(traced)
back = ''
do for [j = nt:1:-1] { back = back . ' ' . word(traced, j) }
first = words(traced) > 0 ? int(word(traced, 1)) : 0

if (nt > 0) {
  set key invert
  set output out . '/compare-angle.png'
  set title 'Angle x_1 of each law, and the reference x_{1,d}'
  set ylabel 'angle [rad]'
  plot for [s in back] trace(int(s)) using 't':'x1' title traced_label(int(s)) with lines lt int(s) lw 2, \
       trace(first) using 't':'x1d' title 'x_{1,d}' with lines lt 9

  set output out . '/compare-e1.png'
  set multiplot layout 2,1 title 'Angle error e_1 of each law'
  set ylabel 'e_1 [rad]'
  set title 'whole iteration'
  plot for [s in back] trace(int(s)) using 't':'e1' title traced_label(int(s)) with lines lt int(s)
  set title '|e_1| on a log scale'
  set ylabel '|e_1| [rad]'
  set logscale y
  set format y '10^{%T}'
  plot for [s in back] trace(int(s)) using 't':(abs(column('e1')) > 0 ? abs(column('e1')) : NaN) title traced_label(int(s)) with lines lt int(s)
  unset logscale y
  set format y '% h'
  unset multiplot
  set key noinvert
}

set xlabel 'iteration k'
last = 0
do for [i = 1:n] { stats summary(i) using 'iteration' nooutput; last = STATS_max > last ? STATS_max : last }
set xrange [0.5:last + 0.5]
# A tic and a point per iteration for a short run; lines and automatic tics for a long one.
many = last > 40
if (many) { set xtics autofreq; set mxtics default } else { set xtics 1; set mxtics 1 }
sty = many ? 'lines' : 'linespoints'
set logscale y
set format y '10^{%T}'

set output out . '/compare-J.png'
set title 'J_k per iteration: max_t |s_φ| (fixed-layer: max_t |s_η|, cf. paper Figs. 7, 8, 11)'
set ylabel 'J_k [rad/s]'
plot for [i = 1:n] summary(i) using 'iteration':'J' title label(i) with @sty lt i pt 7, \
     bs title sprintf('b_s = %g', bs) with lines lt 10

# max |e1| for t >= 2 s; a trial shorter than 2 s has none (0): rms e1 instead.
settled = 0
do for [i = 1:n] { stats summary(i) using 'max_abs_e1_after_2s' nooutput; if (STATS_max > 0) { settled = 1 } }
col = settled ? 'max_abs_e1_after_2s' : 'rms_e1'
name = settled ? 'max_{t ≥ 2 s} |e_1|' : 'rms e_1'
set output out . '/compare-tracking.png'
set title 'Tracking error per iteration: ' . name . (settled ? '' : ' (the trial is shorter than 2 s)')
set ylabel name . ' [rad]'
plot for [i = 1:n] summary(i) using 'iteration':col title label(i) with @sty lt i pt 7

# The control effort per iteration: rms u and max |u| (a growing chatter or start spike shows here).
set output out . '/compare-control.png'
set multiplot layout 2,1 title 'Control input per iteration'
set title 'rms u'
set ylabel 'rms u [V]'
unset xlabel
plot for [i = 1:n] summary(i) using 'iteration':'rms_u' title label(i) with @sty lt i pt 7
set title 'max_t |u|'
set ylabel 'max |u| [V]'
set xlabel 'iteration k'
plot for [i = 1:n] summary(i) using 'iteration':'max_abs_u' title label(i) with @sty lt i pt 7
unset multiplot
