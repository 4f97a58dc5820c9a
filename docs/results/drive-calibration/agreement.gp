set terminal svg size 900,420 font 'sans,12'
set output 'agreement.svg'
set logscale x
set xlabel 'drive ratio R (spring torque at full amplitude / head gravity torque)'
set ylabel 'Spearman rho against Tables A.1-A.3'
set yrange [-1:1]
set key outside right
set grid
set arrow from 3.16, graph 0 to 3.16, graph 1 nohead dt 2 lc rgb '#444444'
set label 'chosen R = 3.16' at 3.16, graph 0.95 offset 0.5,0
set arrow from 0.906, graph 0 to 0.906, graph 1 nohead dt 3 lc rgb '#aa0000'
set label 'servo (0.906)' at 0.906, graph 0.05 offset 0.5,0 tc rgb '#aa0000'
plot 'agreement.dat' using 1:2 with linespoints title 'level', 'agreement.dat' using 1:3 with linespoints title 'rotation', 'agreement.dat' using 1:4 with linespoints title 'slippery', 'agreement.dat' using 1:5 with linespoints title 'weighted', 'agreement.dat' using 1:6 with linespoints title 'unlevel', 'agreement.dat' using 1:7 with linespoints title 'rough', 'agreement.dat' using 1:8 with linespoints lw 3 lc rgb 'black' title 'mean', '+' using (0.906):(-0.2284) every ::0::0 with points pt 7 ps 2 lc rgb '#aa0000' title 'servo, mean'
