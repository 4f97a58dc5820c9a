reset session
set terminal svg size 640,260 noenhanced font "sans,10" background "#ffffff"
set output "feature_length.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 1,2 title "normalised score against length"
set xrange [2:7]
set yrange [-0.05:1.05]
set xlabel "length"
set ylabel "normalised score"
set key top right font ",8"
set title "slippery  (r = -0.4942, p = 0.671)"
plot "feature_length.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
set title "weighted  (r = -0.5181, p = 0.653)"
plot "feature_length.dat" index 1 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle
unset multiplot
unset output
