#!/bin/sh
# Regenerates the PNG figures of docs/EXPERIMENTS.md from the experiments' CSV files.
#   bench/plot_experiments.sh CSV_DIR FIGURE_DIR
# CSV_DIR holds accuracy.csv, stability.csv and icp.csv (any of them may be missing).
# Needs gnuplot with the pngcairo terminal (Debian: apt-get install gnuplot-nox) and awk.
set -eu
csv=${1:?csv directory}
fig=${2:?figure directory}
mkdir -p "$fig"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# curve CSV OUT CONDITION X Y: writes the rows of CSV matching the awk CONDITION as "x y" to OUT.
# Rows whose y is nan (a method that refused every trial) are left out.
curve() {
  awk -F, "NR > 1 && ($3) { y = $5; if (y \"\" != \"nan\" && y \"\" != \"-nan\") print $4, y }" "$1" > "$2"
}

# The methods drawn in the accuracy figures, with the papers' labels.
acc_methods="arun_svd:SVD horn_matrix:OM horn_quaternion:UQ walker_dual_quaternion:DQ \
exact_so3:exact-SO3-eq27 exact_so3_svd:exact-SO3-SVD-eq30 exact_o3:exact-O3-eq17"
all_methods="arun_svd arun_svd_o3 horn_matrix horn_quaternion walker_dual_quaternion affine \
affine_o3 affine_o3_svd affine_so3 exact_o3 exact_o3_svd exact_so3 exact_so3_svd"

if [ -f "$csv/accuracy.csv" ]; then
  for what in t q; do
    if [ $what = t ]; then col='$7'; ylabel='mean ||T_{alg} - T_{true}||'; name=accuracy_translation
    else col='$8'; ylabel='mean ||q_{alg} - q_{true}||'; name=accuracy_rotation; fi
    {
      echo "set terminal pngcairo size 1400,1000 font ',10'"
      echo "set output '$fig/$name.png'"
      echo "set multiplot layout 2,2 title 'Lorusso et al. 3.1 accuracy, 100 trials per point: $ylabel vs N (mean over the trials answered with det R = +1; refusals and reflections left out)'"
      echo "set logscale xy; set format y '10^{%L}'; set grid; set key bottom left font ',9'"
      echo "set xlabel 'N'; set ylabel '$ylabel'"
      for sigma in 0 0.001 0.01 0.1; do
        echo "set title 'sigma = $sigma'"
        sep="plot "
        pt=1
        for m in $acc_methods; do
          id=${m%%:*}; label=${m#*:}
          f="$tmp/acc_${what}_${sigma}_$id.dat"
          curve "$csv/accuracy.csv" "$f" "\$1 + 0 == $sigma && \$3 == \"$id\"" '$2' "$col"
          printf "%s'%s' using 1:2 with linespoints pt %d title '%s'" "$sep" "$f" $pt "$label"
          sep=", "
          pt=$((pt + 1))
        done
        echo
      done
      echo "unset multiplot"
    } | gnuplot
  done
fi

if [ -f "$csv/stability.csv" ]; then
  # Fig. 2 style: SVD for several N and sigma, per degeneracy kind and noise model.
  {
    echo "set terminal pngcairo size 1700,1500 font ',10'"
    echo "set output '$fig/stability_svd.png'"
    echo "set multiplot layout 3,2 title 'Lorusso et al. 3.2, SVD (arun-svd): mean control-point RMS error vs degeneracy ratio (answered trials only)'"
    echo "set logscale xy; set format x '10^{%L}'; set format y '10^{%L}'; set grid; set key outside right top font ',8'"
    echo "set xlabel 'degeneracy ratio'; set ylabel 'control RMS error'"
    for kind in plane line point; do
      for noise in isotropic anisotropic; do
        echo "set title '$kind, $noise noise'"
        sep="plot "
        for sigma in 0 0.001 0.01; do
          nz=$noise
          [ "$sigma" = 0 ] && nz=isotropic  # sigma = 0 is run once, under "isotropic"
          for n in 10 100 1000; do
            f="$tmp/svd_${kind}_${noise}_${sigma}_$n.dat"
            curve "$csv/stability.csv" "$f" \
              "\$1 == \"$kind\" && \$2 == \"$nz\" && \$3 + 0 == $sigma && \$4 + 0 == $n && \$6 == \"arun_svd\"" \
              '$5' '$10'
            [ -s "$f" ] || continue
            printf "%s'%s' using 1:2 with linespoints title 'N=%s sigma=%s'" "$sep" "$f" "$n" "$sigma"
            sep=", "
          done
        done
        echo
      done
    done
    echo "unset multiplot"
  } | gnuplot

  # Fig. 3 style: N = 1000, sigma = 0, every method; and where each method refuses.
  for what in error answered; do
    if [ $what = error ]; then col='$10'; ylabel='mean control RMS error'; name=stability_methods_n1000_sigma0
      note=' (mean over answered trials; a curve ends where every trial is refused)'
    else col='$8 / $7'; ylabel='fraction of trials answered'; name=stability_answered_n1000_sigma0
      note=' (refused: collinear, planar, ambiguous, ...)'; fi
    {
      echo "set terminal pngcairo size 1400,1400 font ',10'"
      echo "set output '$fig/$name.png'"
      echo "set multiplot layout 3,1 title 'Lorusso et al. 3.2, N = 1000, sigma = 0: $ylabel vs degeneracy ratio$note'"
      echo "set logscale x; set format x '10^{%L}'; set grid; set key outside right font ',9'"
      if [ $what = error ]; then echo "set logscale y; set format y '10^{%L}'"; else echo "set yrange [-0.05:1.05]"; fi
      echo "set xlabel 'degeneracy ratio'; set ylabel '$ylabel'"
      for kind in plane line point; do
        echo "set title '$kind'"
        sep="plot "
        pt=1
        for id in $all_methods; do
          f="$tmp/m_${what}_${kind}_$id.dat"
          curve "$csv/stability.csv" "$f" \
            "\$1 == \"$kind\" && \$2 == \"isotropic\" && \$3 + 0 == 0 && \$4 + 0 == 1000 && \$6 == \"$id\"" \
            '$5' "$col"
          pt=$((pt + 1))
          [ -s "$f" ] || continue
          printf "%s'%s' using 1:2 with linespoints pt %d title '%s' noenhanced" "$sep" "$f" $pt "$id"
          sep=", "
        done
        echo
      done
      echo "unset multiplot"
    } | gnuplot
  done
fi

if [ -f "$csv/icp.csv" ]; then
  {
    echo "set terminal pngcairo size 1200,500 font ',10'"
    echo "set output '$fig/makovetskii_icp.png'"
    echo "set multiplot layout 1,2 title 'Makovetskii et al. 7: ICP convergence rate vs rotation angle'"
    echo "set grid; set yrange [-0.05:1.05]; set xrange [-5:95]; set key bottom left"
    echo "set xlabel 'rotation angle (degrees)'; set ylabel 'convergence rate'"
    for cloud in bunny armadillo_low; do
      for m in PtP_es PtP_pr; do
        curve "$csv/icp.csv" "$tmp/icp_${cloud}_$m.dat" "\$1 == \"$cloud\" && \$3 == \"$m\"" '$2' '$6'
      done
      echo "set title '$cloud' noenhanced"
      echo "plot '$tmp/icp_${cloud}_PtP_es.dat' using 1:2 with linespoints title 'PtP-es (exact SO(3), kExactSO3)', '$tmp/icp_${cloud}_PtP_pr.dat' using 1:2 with linespoints title 'PtP-pr (affine projected onto SO(3))'"
    done
    echo "unset multiplot"
  } | gnuplot
fi
echo "figures written to $fig"
