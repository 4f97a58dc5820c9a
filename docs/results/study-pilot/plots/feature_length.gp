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
set title "level  (r = -0.0475, p = 0.883)"
plot "feature_length.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
set title "rotation  (r = -0.3371, p = 0.284)"
plot "feature_length.dat" index 1 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "slippery  (r = -0.1163, p = 0.719)"
plot "feature_length.dat" index 2 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "weighted  (r = -0.008852, p = 0.978)"
plot "feature_length.dat" index 3 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "unlevel  (r = -0.1019, p = 0.753)"
plot "feature_length.dat" index 4 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
set title "rough  (r = -0.1003, p = 0.756)"
plot "feature_length.dat" index 5 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
unset multiplot
unset output
