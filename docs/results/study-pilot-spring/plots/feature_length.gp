reset session
set terminal svg size 960,520 noenhanced font "sans,10" background "#ffffff"
set output "feature_length.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 2,3 title "normalised score against length"
set xrange [1:10]
set yrange [-0.05:1.05]
set xlabel "length"
set ylabel "normalised score"
set key top right font ",8"
set title "level  (r = -0.4048, p = 0.192)"
plot "feature_length.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
set title "rotation  (r = -0.2441, p = 0.444)"
plot "feature_length.dat" index 1 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "slippery  (r = -0.5399, p = 0.07)"
plot "feature_length.dat" index 2 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "weighted  (r = -0.1864, p = 0.562)"
plot "feature_length.dat" index 3 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "unlevel  (r = -0.3255, p = 0.302)"
plot "feature_length.dat" index 4 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "rough  (r = -0.1362, p = 0.673)"
plot "feature_length.dat" index 5 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
unset multiplot
unset output
