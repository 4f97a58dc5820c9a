reset session
set terminal svg size 720,360 noenhanced font "sans,10" background "#ffffff"
set output "scores_2_insect.svg"
set datafile separator "\t"
set datafile missing "?"
set title "insect: normalised scores"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set yrange [0:1.05]
set ylabel "normalised score"
set xrange [-0.5:5.5]
set key outside right top
set grid ytics
plot for [i=2:5] "scores_2_insect.dat" using i:xtic(1) title columnhead(i)
unset output
