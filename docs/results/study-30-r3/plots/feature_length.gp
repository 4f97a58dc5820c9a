reset session
set terminal svg size 960,520 noenhanced font "sans,10" background "#ffffff"
set output "feature_length.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 2,3 title "normalised score against length"
set xrange [2:7]
set yrange [-0.05:1.05]
set xlabel "length"
set ylabel "normalised score"
set key top right font ",8"
set title "level  (r = -0.5183, p = 0.653)"
plot "feature_length.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
set title "rotation  (r = -1, p = 0.000184)"
plot "feature_length.dat" index 1 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "slippery  (r = -0.4722, p = 0.687)"
plot "feature_length.dat" index 2 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "weighted  (r = -0.4965, p = 0.669)"
plot "feature_length.dat" index 3 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "unlevel  (r = -0.511, p = 0.659)"
plot "feature_length.dat" index 4 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "rough  (r = -0.65, p = 0.55)"
plot "feature_length.dat" index 5 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
unset multiplot
unset output
