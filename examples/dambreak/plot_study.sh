#!/usr/bin/env bash
# Charts of a `sph-dambreak study` folder, with gnuplot (Debian gnuplot-nox):
#   DIR/charts/gauges_<run>.png   H2, H4 and P1 of each completed run against the measurements
#   DIR/charts/speed_accuracy.png wall time against error (mean NRMSE of H2 and H4), every run a
#                                 point, the fastest-for-its-accuracy runs joined
#   DIR/charts/stability.png      largest stable Courant number per case, if DIR/stability.csv
# usage: plot_study.sh STUDY_DIR [MEASURED_CSV]
set -euo pipefail
dir=${1:?usage: plot_study.sh STUDY_DIR [MEASURED_CSV]}
here=$(cd "$(dirname "$0")" && pwd)
measured=${2:-$here/data/measured_H2_H4_P1.csv}
command -v gnuplot >/dev/null || { echo "plot_study.sh: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 1; }
mkdir -p "$dir/charts"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
grep -v '^#' "$measured" | tail -n +2 | tr ',' ' ' > "$tmp/measured.dat"

# One chart per run that has outputs.
tail -n +2 "$dir/study.csv" | while IFS=, read -r case integ filt visc dx n status tfail wall rate e2 e4 rest; do
  out=${rest##*,}
  extra=$(echo "$rest" | awk -F, 'NF > 6 && $7 != "none" { print " + " $7 " shifting" }')
  case "$out" in *_twin) integ="twin: $integ" ;; esac
  [ -f "$out/gauges.csv" ] || continue
  name="dx${dx}_$(basename "$out")"
  tail -n +2 "$out/gauges.csv" | tr ',' ' ' > "$tmp/g.dat"
  tail -n +2 "$out/pressure.csv" | tr ',' ' ' > "$tmp/p.dat"
  gnuplot <<GP
set terminal png size 1200,900
set output "$dir/charts/gauges_${name}.png"
set multiplot layout 3,1 title "case ${case}: ${integ} + ${filt} + ${visc}${extra}, dx = ${dx} m, ${status}"
set xrange [0:6]
set key top right
set ylabel "H2 [m]"
plot "$tmp/measured.dat" u 1:2 w l lc rgb "black" t "measured", "$tmp/g.dat" u 1:3 w l lc rgb "red" t "sph"
set ylabel "H4 [m]"
plot "$tmp/measured.dat" u 1:3 w l lc rgb "black" t "measured", "$tmp/g.dat" u 1:5 w l lc rgb "red" t "sph"
set ylabel "P1 [Pa]"
set yrange [-10000:40000]
set xlabel "t [s]"
plot "$tmp/measured.dat" u 1:4 w l lc rgb "black" t "measured", "$tmp/p.dat" u 1:2 w l lc rgb "red" t "sph"
unset multiplot
GP
done

# Speed against accuracy: x = error, y = wall time; the Pareto front (no run both faster and
# more accurate) joined.
awk -F, 'NR > 1 && $11 != "null" && $12 != "null" {
  err = ($11 + $12) / 2; label = ($1 == 0 ? $2 "+" $3 "+" $4 : "case " $1);
  if ($NF ~ /_twin$/) label = label " twin";
  else if (NF > 18 && $19 != "none") label = label " + " $19 " shifting";
  label = label " dx " $5;
  if ($7 != "completed") label = label " (unstable)";
  printf "%.6f %.3f %s \"%s\"\n", err, $9, ($7 == "completed" ? 1 : 2), label }' "$dir/study.csv" |
  sort -g > "$tmp/points.dat"
awk 'BEGIN { best = 1e300 } $3 == 1 { if ($2 < best) { best = $2; print } }' "$tmp/points.dat" > "$tmp/front.dat"
[ -s "$tmp/points.dat" ] && gnuplot <<GP
set terminal png size 1100,750
set output "$dir/charts/speed_accuracy.png"
set title "MARIN dam break: wall time against error (mean NRMSE of H2 and H4 over the time reached)"
set xlabel "error (mean NRMSE of H2, H4)"
set ylabel "wall time [s]"
set logscale y
set key top right
plot "$tmp/points.dat" u 1:(\$3 == 1 ? \$2 : 1/0) w p pt 7 ps 1.5 lc rgb "blue" t "completed", \
     "$tmp/points.dat" u 1:(\$3 == 2 ? \$2 : 1/0) w p pt 6 ps 1.5 lc rgb "red" t "unstable (error over the time reached)", \
     "$tmp/front.dat" u 1:2 w l lc rgb "blue" t "fastest for its accuracy", \
     "$tmp/points.dat" u 1:2:4 w labels offset 1,0.5 left font ",8" notitle
GP

# Stability chart, when DIR/stability.csv (from `sph-dambreak stability`) is there: the largest
# Courant number each composition runs without the monitor firing.
if [ -f "$dir/stability.csv" ]; then
  awk -F, 'NR > 1 { c = ($7 == "null" ? 0 : $7); printf "%d %s \"%s\"\n", $1, c, $2 " + " $3 " + " $4 }' \
    "$dir/stability.csv" > "$tmp/stab.dat"
  gnuplot <<GP
set terminal png size 1100,650
set output "$dir/charts/stability.png"
set title "Largest stable Courant number (bisection; short run at a coarse dx)"
set ylabel "Courant number"
set yrange [0:1.5]
set xrange [0.3:12.7]
set xtics 1
set xlabel "case"
set style fill solid 0.6
set boxwidth 0.7
plot "$tmp/stab.dat" u 1:2 w boxes lc rgb "steelblue" notitle, \
     "$tmp/stab.dat" u 1:(\$2 + 0.02):3 w labels rotate by 90 left font ",8" notitle
GP
fi
echo "charts written to $dir/charts"
