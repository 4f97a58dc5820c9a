reset session
set terminal svg size 320,260 noenhanced font "sans,10" background "#ffffff"
set output "feature_length.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 1,1 title "normalised score against length"
set xrange [2:7]
set yrange [-0.05:1.05]
set xlabel "length"
set ylabel "normalised score"
set key top right font ",8"
set title "level  (r = -0.512, p = 0.658)"
plot "feature_length.dat" index 0 using 1:2:3 with points pt 7 ps 0.8 lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
unset multiplot
unset output
