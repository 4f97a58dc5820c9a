reset session
set terminal svg size 960,520 noenhanced font "sans,10" background "#ffffff"
set output "feature_spines.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 2,3 title "normalised score against spines"
set xrange [0:14]
set yrange [-0.05:1.05]
set xlabel "spines"
set ylabel "normalised score"
set key top right font ",8"
set title "level  (r = -0.7697, p = 0.441)"
plot "feature_spines.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
set title "rotation  (r = -0.9448, p = 0.212)"
plot "feature_spines.dat" index 1 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "slippery  (r = -0.7347, p = 0.475)"
plot "feature_spines.dat" index 2 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "weighted  (r = -0.7532, p = 0.457)"
plot "feature_spines.dat" index 3 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "unlevel  (r = -0.7642, p = 0.446)"
plot "feature_spines.dat" index 4 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "rough  (r = -0.8629, p = 0.337)"
plot "feature_spines.dat" index 5 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
unset multiplot
unset output
