# The figures of common/math/ROBUST_LEARNING.md from learning_mechanism's CSV files:
#   gnuplot -c tests/bench/learning_mechanism.gp DIR OUT_DIR
# DIR holds printed/, cap/, robust/ (growth.csv between iterations 20 and 60) and printed-start/,
# cap-start/, robust-start/ (start.csv over 200 iterations); tests/bench/learning_mechanism.sh makes them.
dir = ARG1 . '/'
out = ARG2 . '/'
load 'deploy/report/common.gp'
set rmargin 24

set output out . 'mechanism-growth.png'
set multiplot layout 2,1 title 'Growth of u per iteration, by frequency: measured (iterations 20 to 60) and predicted |T|'
set xlabel 'frequency [Hz]'
set ylabel 'growth per iteration'
set title 'the printed law at Ts = 0.1 ms (G = 0.128)'
plot dir . 'printed/growth.csv' using 'f_hz':'measured' title 'measured' with points lt 1 pt 7, \
     '' using 'f_hz':'predicted' title 'predicted |T|' with lines lt 2, \
     1 title 'no growth' with lines lt 9
set title '1 ms with the safeguard (G = 0.089), without and with the Q filter (robust-1khz)'
set yrange [0.9:1.07]
plot dir . 'cap/growth.csv' using 'f_hz':'measured' title 'measured, no Q' with points lt 1 pt 7, \
     '' using 'f_hz':'predicted' title 'predicted |T|' with lines lt 2, \
     dir . 'robust/growth.csv' using 'f_hz':'measured' title 'measured, Q 10 Hz' with points lt 3 pt 5, \
     '' using 'f_hz':'predicted_robust' title 'predicted |Q T|' with lines lt 3, \
     1 title 'no growth' with lines lt 9
unset multiplot
set yrange [*:*]

set output out . 'mechanism-start.png'
set title 'The start-of-iteration spike: max |u| over the first 50 ms of each iteration'
set xlabel 'iteration k'
set ylabel 'max_{t < 50 ms} |u| [V]'
plot dir . 'printed-start/start.csv' using 'iteration':'max_abs_u_start' title 'printed, 0.1 ms' with lines lt 1, \
     dir . 'cap-start/start.csv' using 'iteration':'max_abs_u_start' title '1 ms, safeguard' with lines lt 2, \
     dir . 'robust-start/start.csv' using 'iteration':'max_abs_u_start' title 'robust-1khz' with lines lt 3
