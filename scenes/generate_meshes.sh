#!/usr/bin/env bash
# Regenerates the scene meshes scenes/meshes/{kidney,tumour,tool}.msh (and the Hertz blocks
# hertz_block{,_test}.msh and the resampled kidneys and tumours) from scenes/meshes/src/*.geo
# with gmsh (Debian's 4.8.4; used offline only, the programs read the .msh files). Every mesh is
# generated twice and compared (one thread and a fixed seed make the output byte-identical), any gmsh
# warning or error is a failure, and the point / tetrahedron counts must be within +-10 % of the
# paper's (kidney 1922 / 6538, tumour 206 / 583, tool 54 / 164). Prints counts and quality figures.
#
# Usage: scenes/generate_meshes.sh     (from any directory)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
src="$here/meshes/src"
out="$here/meshes"

if ! command -v gmsh > /dev/null 2>&1; then
  echo "error: gmsh not found (Debian: apt-get install gmsh; the meshes were made with 4.8.4)" >&2
  exit 1
fi
version="$(gmsh --version 2>&1 | tail -n 1)"
echo "gmsh $version"
if [[ "$version" != "4.8.4" ]]; then
  echo "note: the sizes in meshes/src were tuned with gmsh 4.8.4; other versions give other meshes" >&2
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# Statistics of a Gmsh ASCII v4.1 mesh (triangles and tetrahedra): counts, orientation, dihedral
# angles, lumped node masses (sum of incident tetrahedron volume / 4, density 1). Optional
# -v hilum="cx,cy,cz,r": also the bounding box of the nodes on that sphere (the hilum surface).
read -r -d '' STATS_AWK << 'AWK' || true
function acos(x) { return atan2(sqrt(1 - x * x), x) }
BEGIN { pi = atan2(0, -1); sec = ""; if (hilum != "") { split(hilum, H, ",") } }
/^\$Nodes$/ { sec = "nodes"; hdr = 1; next }
/^\$EndNodes$/ { sec = ""; next }
/^\$Elements$/ { sec = "elems"; hdr = 1; next }
/^\$EndElements$/ { sec = ""; next }
sec == "nodes" {
  if (hdr) { nnodes = $2; hdr = 0; next }
  if (ntags == 0 && ncoor == 0) { ntags = $4; ncoor = $4; k = 0; if ($3 != 0) { print "parametric nodes not supported" > "/dev/stderr"; exit 2 } next }
  if (ntags > 0) { tagq[k++] = $1; ntags--; if (ntags == 0) k = 0; next }
  t = tagq[k++]; X[t] = $1; Y[t] = $2; Z[t] = $3; ncoor--; if (ncoor == 0) k = 0; next
}
sec == "elems" {
  if (hdr) { hdr = 0; eleft = 0; next }
  if (eleft == 0) { etype = $3; eleft = $4; next }
  eleft--
  if (etype == 2) { ntri++; next }
  if (etype != 4) { nother++; next }
  ntet++
  for (i = 0; i < 4; i++) v[i] = $(i + 2)
  ux = X[v[1]] - X[v[0]]; uy = Y[v[1]] - Y[v[0]]; uz = Z[v[1]] - Z[v[0]]
  wx = X[v[2]] - X[v[0]]; wy = Y[v[2]] - Y[v[0]]; wz = Z[v[2]] - Z[v[0]]
  sx = X[v[3]] - X[v[0]]; sy = Y[v[3]] - Y[v[0]]; sz = Z[v[3]] - Z[v[0]]
  vol = ((uy * wz - uz * wy) * sx + (uz * wx - ux * wz) * sy + (ux * wy - uy * wx) * sz) / 6
  if (vol <= 0) { nneg++; vol = -vol }
  totvol += vol
  for (i = 0; i < 4; i++) { mass[v[i]] += vol / 4; used[v[i]] = 1 }
  for (m = 0; m < 4; m++) {  # unit normal of the face opposite vertex m, pointing away from it
    a = v[(m + 1) % 4]; b = v[(m + 2) % 4]; c = v[(m + 3) % 4]
    ux = X[b] - X[a]; uy = Y[b] - Y[a]; uz = Z[b] - Z[a]; wx = X[c] - X[a]; wy = Y[c] - Y[a]; wz = Z[c] - Z[a]
    cx = uy * wz - uz * wy; cy = uz * wx - ux * wz; cz = ux * wy - uy * wx
    if (cx * (X[v[m]] - X[a]) + cy * (Y[v[m]] - Y[a]) + cz * (Z[v[m]] - Z[a]) > 0) { cx = -cx; cy = -cy; cz = -cz }
    l = sqrt(cx * cx + cy * cy + cz * cz); NX[m] = cx / l; NY[m] = cy / l; NZ[m] = cz / l
  }
  for (p = 0; p < 4; p++) for (q = p + 1; q < 4; q++) {
    cs = NX[p] * NX[q] + NY[p] * NY[q] + NZ[p] * NZ[q]
    if (cs > 1) cs = 1
    if (cs < -1) cs = -1
    ang = 180 - acos(cs) * 180 / pi
    if (ndih == 0 || ang < mindih) mindih = ang
    if (ndih == 0 || ang > maxdih) maxdih = ang
    sumdih += ang; ndih++
  }
}
END {
  nused = 0; minm = -1; maxm = 0; nh = 0
  for (t in X) {
    if (hilum != "") {
      d = sqrt((X[t] - H[1]) ^ 2 + (Y[t] - H[2]) ^ 2 + (Z[t] - H[3]) ^ 2)
      if (d > H[4] - 1e-3 && d < H[4] + 1e-3) {
        if (nh == 0) { x0 = x1 = X[t]; y0 = y1 = Y[t]; z0 = z1 = Z[t] }
        if (X[t] < x0) x0 = X[t]; if (X[t] > x1) x1 = X[t]
        if (Y[t] < y0) y0 = Y[t]; if (Y[t] > y1) y1 = Y[t]
        if (Z[t] < z0) z0 = Z[t]; if (Z[t] > z1) z1 = Z[t]
        nh++
      }
    }
    if (!(t in used)) continue
    nused++; m = mass[t]
    if (minm < 0 || m < minm) minm = m
    if (m > maxm) maxm = m
  }
  meanm = totvol / nused
  printf "points %d tets %d triangles %d other_elements %d unused_points %d inverted_tets %d\n", nnodes, ntet, ntri, nother, nnodes - nused, nneg
  printf "volume_mm3 %.1f tets_per_point %.3f\n", totvol, ntet / nnodes
  printf "dihedral_deg_min %.2f dihedral_deg_mean %.2f dihedral_deg_max %.2f\n", mindih, sumdih / ndih, maxdih
  printf "node_mass_min_over_mean %.3f node_mass_max_over_mean %.3f\n", minm / meanm, maxm / meanm
  if (hilum != "") printf "hilum_nodes %d hilum_bbox_mm %.2f %.2f %.2f %.2f %.2f %.2f\n", nh, x0, y0, z0, x1, y1, z1
}
AWK

# name, paper points, paper tetrahedra, [hilum sphere "cx,cy,cz,r" in mm: see meshes/src/kidney.geo]
meshes=(
  "kidney 1922 6538 0,-38,0,20"
  "tumour 206 583"
  "tool 54 164"
)

fail=0
for entry in "${meshes[@]}"; do
  read -r name paper_points paper_tets hilum <<< "$entry"
  for run in 1 2; do
    if ! gmsh "$src/$name.geo" -3 -nt 1 -format msh41 -o "$tmp/$name.$run.msh" > "$tmp/$name.$run.log" 2>&1; then
      cat "$tmp/$name.$run.log" >&2
      echo "error: gmsh failed on $name.geo" >&2
      exit 1
    fi
    if grep -qiE 'warning|error' "$tmp/$name.$run.log"; then
      grep -iE 'warning|error' "$tmp/$name.$run.log" >&2
      echo "error: gmsh reported warnings/errors on $name.geo" >&2
      exit 1
    fi
  done
  if ! cmp -s "$tmp/$name.1.msh" "$tmp/$name.2.msh"; then
    echo "error: $name.msh differs between two identical runs (not reproducible)" >&2
    exit 1
  fi
  stats="$(awk -v hilum="${hilum:-}" "$STATS_AWK" "$tmp/$name.1.msh")"
  quality="$(grep -E 'worst = .* average = ' "$tmp/$name.1.log" | tail -n 1 \
             | sed -E 's/.*worst = ([0-9.e-]+) \/ average = ([0-9.e-]+).*/\1 \2/')"
  echo "== $name.msh (paper: $paper_points points / $paper_tets tetrahedra)"
  echo "$stats" | sed 's/^/   /'
  echo "   gmsh quality (gamma) worst / average: ${quality/ / \/ }"
  points="$(awk '/^points/ { print $2 }' <<< "$stats")"
  tets="$(awk '/^points/ { print $4 }' <<< "$stats")"
  bad="$(awk '/^points/ { print $10 + $12 + $8 }' <<< "$stats")"
  mindih="$(awk '/^dihedral/ { print $2 }' <<< "$stats")"
  for pair in "points $points $paper_points" "tetrahedra $tets $paper_tets"; do
    read -r what got want <<< "$pair"
    if ! awk -v g="$got" -v w="$want" 'BEGIN { exit !(g >= 0.9 * w && g <= 1.1 * w) }'; then
      echo "error: $name has $got $what, not within 10 % of the paper's $want" >&2
      fail=1
    fi
  done
  if [[ "$bad" != "0" ]]; then
    echo "error: $name has unused points, inverted tetrahedra or unexpected element types" >&2
    fail=1
  fi
  if ! awk -v d="$mindih" 'BEGIN { exit !(d >= 5) }'; then
    echo "error: $name has a sliver (minimum dihedral angle $mindih deg < 5 deg)" >&2
    fail=1
  fi
done
if [[ "$fail" != "0" ]]; then
  echo "error: meshes not written" >&2
  exit 1
fi
# The other meshes come from the same sources with other sizes (gmsh -setnumber); no paper counts
# to meet, the other checks as above, and a target tetrahedron count (+-10 %) where one is given.
#   The Hertz validation block: one source, two sizings (bench and test).
#   The resampled kidney scene (speed against accuracy and scaling): kidney.geo and
#   tumour.geo with every size scaled by size_factor (the same surface grading, finer or coarser),
#   at about 1/4, 1/2, 2 and 4 x the paper's tetrahedra (kidney 6538, tumour 583), plus kidneys of
#   ~500 and ~50 000 tetrahedra for the scaling runs. The factors were found by trying (the count
#   goes as ~size^-2.4 on these surface-graded meshes); 1 x is kidney.msh / tumour.msh.
# output name, source, target tetrahedra ("-": none), gmsh -setnumber arguments
others=(
  "hertz_block hertz_block -"
  "hertz_block_test hertz_block - -setnumber h0 0.25 -setnumber r1 8"
  "kidney_500 kidney 500 -setnumber size_factor 3.1"
  "kidney_0.25x kidney 1635 -setnumber size_factor 1.77"
  "kidney_0.5x kidney 3269 -setnumber size_factor 1.325"
  "kidney_2x kidney 13076 -setnumber size_factor 0.75"
  "kidney_4x kidney 26152 -setnumber size_factor 0.558"
  "kidney_50k kidney 50000 -setnumber size_factor 0.426"
  "tumour_0.25x tumour 146 -setnumber size_factor 1.58"
  "tumour_0.5x tumour 292 -setnumber size_factor 1.325"
  "tumour_2x tumour 1166 -setnumber size_factor 0.78"
  "tumour_4x tumour 2332 -setnumber size_factor 0.594"
)
for entry in "${others[@]}"; do
  read -r name source target args <<< "$entry"
  for run in 1 2; do
    # shellcheck disable=SC2086  # args is a list of gmsh options
    if ! gmsh "$src/$source.geo" $args -3 -nt 1 -format msh41 -o "$tmp/$name.$run.msh" \
        > "$tmp/$name.$run.log" 2>&1; then
      cat "$tmp/$name.$run.log" >&2
      echo "error: gmsh failed on $source.geo ($name)" >&2
      exit 1
    fi
    if grep -qiE 'warning|error' "$tmp/$name.$run.log"; then
      grep -iE 'warning|error' "$tmp/$name.$run.log" >&2
      echo "error: gmsh reported warnings/errors on $source.geo ($name)" >&2
      exit 1
    fi
  done
  if ! cmp -s "$tmp/$name.1.msh" "$tmp/$name.2.msh"; then
    echo "error: $name.msh differs between two identical runs (not reproducible)" >&2
    exit 1
  fi
  hilum=""
  if [[ "$source" == "kidney" ]]; then hilum="0,-38,0,20"; fi
  stats="$(awk -v hilum="$hilum" "$STATS_AWK" "$tmp/$name.1.msh")"
  quality="$(grep -E 'worst = .* average = ' "$tmp/$name.1.log" | tail -n 1 \
             | sed -E 's/.*worst = ([0-9.e-]+) \/ average = ([0-9.e-]+).*/\1 \2/')"
  echo "== $name.msh ($source.geo $args)"
  echo "$stats" | sed 's/^/   /'
  echo "   gmsh quality (gamma) worst / average: ${quality/ / \/ }"
  tets="$(awk '/^points/ { print $4 }' <<< "$stats")"
  bad="$(awk '/^points/ { print $10 + $12 + $8 }' <<< "$stats")"
  mindih="$(awk '/^dihedral/ { print $2 }' <<< "$stats")"
  if [[ "$target" != "-" ]] &&
     ! awk -v g="$tets" -v w="$target" 'BEGIN { exit !(g >= 0.9 * w && g <= 1.1 * w) }'; then
    echo "error: $name has $tets tetrahedra, not within 10 % of its target $target" >&2
    fail=1
  fi
  if [[ "$bad" != "0" ]]; then
    echo "error: $name has unused points, inverted tetrahedra or unexpected element types" >&2
    fail=1
  fi
  if ! awk -v d="$mindih" 'BEGIN { exit !(d >= 5) }'; then
    echo "error: $name has a sliver (minimum dihedral angle $mindih deg < 5 deg)" >&2
    fail=1
  fi
done
if [[ "$fail" != "0" ]]; then
  echo "error: meshes not written" >&2
  exit 1
fi

for entry in "${meshes[@]}" "${others[@]}"; do
  read -r name _ <<< "$entry"
  mv "$tmp/$name.1.msh" "$out/$name.msh"
done
echo "wrote $(printf '%s\n' "${meshes[@]}" "${others[@]}" | awk '{ printf "%s%s.msh", (NR > 1 ? ", " : ""), $1 }') in $out"
