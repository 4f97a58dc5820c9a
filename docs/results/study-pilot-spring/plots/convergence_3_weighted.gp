reset session
set terminal svg size 560,360 noenhanced font "sans,10" background "#ffffff"
set output "convergence_3_weighted.svg"
set datafile separator "\t"
set datafile missing "?"
set title "weighted"
set xlabel "evaluations run"
set ylabel "best fitness so far"
set key bottom right
set grid
plot "convergence_3_weighted.dat" index 0 using 1:3:4 with filledcurves lc 1 fs transparent solid 0.2 notitle, "convergence_3_weighted.dat" index 0 using 1:2 with lines lw 2 lc 1 title "snake", "convergence_3_weighted.dat" index 1 using 1:3:4 with filledcurves lc 2 fs transparent solid 0.2 notitle, "convergence_3_weighted.dat" index 1 using 1:2 with lines lw 2 lc 2 title "starfish", "convergence_3_weighted.dat" index 2 using 1:3:4 with filledcurves lc 3 fs transparent solid 0.2 notitle, "convergence_3_weighted.dat" index 2 using 1:2 with lines lw 2 lc 3 title "insect"
unset output
