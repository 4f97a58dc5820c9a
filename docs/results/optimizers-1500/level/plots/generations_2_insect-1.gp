reset session
set terminal svg size 320,240 noenhanced font "sans,10" background "#ffffff"
set output "generations_2_insect-1.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 1,1 title "insect-1"
set xlabel "generation"
set ylabel "fitness"
set key bottom right font ",8"
set xtics 5
set title "level"
plot "generations_2_insect-1.dat" index 0 using 1:2 with linespoints pt 7 ps 0.4 lc 1 title "best", "generations_2_insect-1.dat" index 0 using 1:3 with lines dt 2 lc 2 title "mean", "generations_2_insect-1.dat" index 1 using 1:2 with linespoints pt 7 ps 0.4 lc 1 notitle, "generations_2_insect-1.dat" index 1 using 1:3 with lines dt 2 lc 2 notitle, "generations_2_insect-1.dat" index 2 using 1:2 with linespoints pt 7 ps 0.4 lc 1 notitle, "generations_2_insect-1.dat" index 2 using 1:3 with lines dt 2 lc 2 notitle, "generations_2_insect-1.dat" index 3 using 1:2 with linespoints pt 7 ps 0.4 lc 1 notitle, "generations_2_insect-1.dat" index 3 using 1:3 with lines dt 2 lc 2 notitle, "generations_2_insect-1.dat" index 4 using 1:2 with linespoints pt 7 ps 0.4 lc 1 notitle, "generations_2_insect-1.dat" index 4 using 1:3 with lines dt 2 lc 2 notitle
unset multiplot
unset output
