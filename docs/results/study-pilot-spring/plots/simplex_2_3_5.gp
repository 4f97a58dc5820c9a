reset session
set terminal svg size 420,400 noenhanced font "sans,10" background "#ffffff"
set output "simplex_2_3_5.svg"
set datafile separator "\t"
set datafile missing "?"
set size ratio -1
unset border
unset xtics
unset ytics
set xrange [-0.2:1.2]
set yrange [-0.15:1.0]
set key top left font ",8"
set object 1 polygon from 0,0 to 1,0 to 0.5,0.8660254 to 0,0 fillstyle empty border lc rgb "#444444"
set label 1 "slippery" at 0,0 right offset -0.5,-0.8
set label 2 "weighted" at 1,0 left offset 0.5,-0.8
set label 3 "rough" at 0.5,0.8660254 center offset 0,1
set title "slippery / weighted / rough"
set style fill transparent solid 0.45 border
plot "simplex_2_3_5.dat" using 1:2:(0.01+0.06*$3):4 with circles lc variable notitle, NaN with points pt 7 lc 1 title "snake", NaN with points pt 7 lc 2 title "starfish", NaN with points pt 7 lc 3 title "insect"
unset output
