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
set title "level  (r = -0.6106, p = 0.035)"
plot "feature_spines.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
set title "rotation  (r = -0.7325, p = 0.00674)"
plot "feature_spines.dat" index 1 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "slippery  (r = -0.5269, p = 0.0784)"
plot "feature_spines.dat" index 2 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "weighted  (r = -0.6377, p = 0.0257)"
plot "feature_spines.dat" index 3 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "unlevel  (r = -0.5231, p = 0.0809)"
plot "feature_spines.dat" index 4 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "rough  (r = -0.7254, p = 0.00758)"
plot "feature_spines.dat" index 5 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
unset multiplot
unset output
