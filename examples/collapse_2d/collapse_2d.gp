# Surge front of the 2D column collapse against Martin & Moyce (1952). Written by sph-collapse-2d
# when gnuplot is on the PATH; by hand (paths relative to the repository root):
#   gnuplot -e "csv='out/collapse_2d/surge_front.csv'; shift=0.15; \
#               measured='examples/data/martin_moyce1952_surge_front.csv'; \
#               png='out/collapse_2d/surge_front.png'" examples/collapse_2d/collapse_2d.gp
# shift: the simulated curve is also drawn delayed by this much in T (the experiment's release
# was not instantaneous); 0 draws only the undelayed one.
if (!exists("csv")) csv = 'out/collapse_2d/surge_front.csv'
if (!exists("measured")) measured = 'examples/data/martin_moyce1952_surge_front.csv'
if (!exists("png")) png = 'out/collapse_2d/surge_front.png'
if (!exists("shift")) shift = 0

set terminal pngcairo size 800,560 font ',11'
set output png
set datafile separator ','
set datafile commentschars '#'
set key top left
set grid
set xlabel 'T = t (2g/a)^{1/2}'
set ylabel 'Z = z/a'
set title 'Collapse of a 2D water column (n^2 = 2): surge front'
set xrange [0:3.5]
set yrange [1:*]
# skip: the CSV written by sph-collapse-2d has a comment and a header line, the measured file
# three comment lines and a header line.
simulated = "csv using 1:2 skip 2 with lines linewidth 2 title 'SPH (instantaneous release)'"
delayed = "csv using ($1 + shift):2 skip 2 with lines linewidth 2 dashtype 2 title sprintf('SPH, delayed by %.2f', shift)"
experiment = "measured using 1:2 skip 4 with points pointtype 7 pointsize 1.2 title 'Martin & Moyce (1952)' noenhanced"
if (shift > 0) {
  plot @simulated, @delayed, @experiment
} else {
  plot @simulated, @experiment
}
