reset session
set terminal svg size 1200,300 noenhanced font "sans,10" background "#ffffff"
set output "optimizers_0_level.svg"
set datafile separator "\t"
set datafile missing "?"
set multiplot layout 1,3 title "level: optimizers compared"
set xlabel "distinct evaluations"
set ylabel "best fitness so far"
set key bottom right font ",8"
set grid
set title "snake-1"
plot "optimizers_0_level.dat" index 0 using 1:3:4 with filledcurves lc 1 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 0 using 1:2 with lines lw 2 lc 1 title "ga", "optimizers_0_level.dat" index 1 using 1:3:4 with filledcurves lc 2 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 1 using 1:2 with lines lw 2 lc 2 title "ga-spine", "optimizers_0_level.dat" index 2 using 1:3:4 with filledcurves lc 3 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 2 using 1:2 with lines lw 2 lc 3 title "cmaes"
set title "starfish-2"
plot "optimizers_0_level.dat" index 3 using 1:3:4 with filledcurves lc 1 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 3 using 1:2 with lines lw 2 lc 1 title "ga", "optimizers_0_level.dat" index 4 using 1:3:4 with filledcurves lc 2 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 4 using 1:2 with lines lw 2 lc 2 title "ga-spine", "optimizers_0_level.dat" index 5 using 1:3:4 with filledcurves lc 3 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 5 using 1:2 with lines lw 2 lc 3 title "cmaes"
set title "insect-1"
plot "optimizers_0_level.dat" index 6 using 1:3:4 with filledcurves lc 1 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 6 using 1:2 with lines lw 2 lc 1 title "ga", "optimizers_0_level.dat" index 7 using 1:3:4 with filledcurves lc 2 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 7 using 1:2 with lines lw 2 lc 2 title "ga-spine", "optimizers_0_level.dat" index 8 using 1:3:4 with filledcurves lc 3 fs transparent solid 0.2 notitle, "optimizers_0_level.dat" index 8 using 1:2 with lines lw 2 lc 3 title "cmaes"
unset multiplot
unset output
