# Shared look of every pam-ilc report figure (loaded by run.gp and compare.gp).
set terminal pngcairo size 900,600 enhanced font 'DejaVu Sans,11' linewidth 1.5
set datafile separator ','
set datafile columnheaders
set grid lc rgb '#d0d0d0'
set key outside right top nobox samplen 2 spacing 1.1
set border lc rgb '#404040'
set lmargin 11   # the same edges for the panels of a figure (the key sits in the right margin)
set rmargin 19
set xlabel 'time t [s]'
# Colours: measured / learned quantities in blue, references and bounds in black or red.
set linetype 1 lc rgb '#1f5fbf' lw 1.5
set linetype 2 lc rgb '#d95f02' lw 1.5
set linetype 3 lc rgb '#1b9e77' lw 1.5
set linetype 4 lc rgb '#7570b3' lw 1.5
set linetype 5 lc rgb '#e7298a' lw 1.5
set linetype 6 lc rgb '#66a61e' lw 1.5
# 9: references (dashed black), 10: bounds such as b_s (dotted red).
set linetype 9 lc rgb 'black' lw 2 dt 2
set linetype 10 lc rgb '#c00000' lw 2 dt 3
