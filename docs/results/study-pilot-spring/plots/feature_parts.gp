reset session
set terminal svg size 960,520 noenhanced font "sans,10" background "#ffffff"
set output "feature_parts.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 2,3 title "normalised score against parts"
set xrange [1:43]
set yrange [-0.05:1.05]
set xlabel "parts"
set ylabel "normalised score"
set key top right font ",8"
set title "level  (r = -0.614, p = 0.0337)"
plot "feature_parts.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
set title "rotation  (r = -0.8999, p = 6.67e-05)"
plot "feature_parts.dat" index 1 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "slippery  (r = -0.5656, p = 0.0553)"
plot "feature_parts.dat" index 2 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "weighted  (r = -0.6312, p = 0.0277)"
plot "feature_parts.dat" index 3 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "unlevel  (r = -0.489, p = 0.107)"
plot "feature_parts.dat" index 4 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "rough  (r = -0.7326, p = 0.00673)"
plot "feature_parts.dat" index 5 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
unset multiplot
unset output
