#!/usr/bin/env bash
# Bad input through the command line: exit code 2, a message naming the JSON path, and no
# output folder. Usage: bad_input.sh HMPS DATA_DIR
set -u
hmps=$1 data=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # name, expected message part, json file, [out dir]
  local name=$1 expect=$2 file=$3 out=${4:-$tmp/out-$1}
  "$hmps" analyze "$file" --out "$out" >"$tmp/stdout" 2>"$tmp/stderr"
  local code=$?
  if [ $code -ne 2 ]; then echo "FAIL $name: exit $code, expected 2"; fail=1; fi
  if ! grep -qF -- "$expect" "$tmp/stderr"; then
    echo "FAIL $name: stderr lacks '$expect':"; cat "$tmp/stderr"; fail=1
  fi
  if [ -z "${4:-}" ] && [ -e "$out" ]; then echo "FAIL $name: output folder created"; fail=1; fi
  [ $fail -eq 0 ] && echo "ok   $name: $(head -c 160 "$tmp/stderr")"
}
mutate() {  # python expression on d, output file
  python3 - "$data/small_cantilever.json" "$2" <<PY
import json, sys
d = json.load(open(sys.argv[1]))
$1
json.dump(d, open(sys.argv[2], "w"))
PY
}
check malformed "malformed JSON" "$data/malformed.json"
mutate 'd["materiel"] = 1' "$tmp/unknown.json"; check unknown_key "/materiel: unknown key" "$tmp/unknown.json"
mutate 'd["lattice"]["l0"] = "x"' "$tmp/type.json"; check wrong_type "/lattice/l0: expected a number" "$tmp/type.json"
mutate 'del d["material"]["density"]' "$tmp/miss.json"; check missing "/material/density: missing" "$tmp/miss.json"
mutate 'd["material"]["E"] = -1' "$tmp/e.json"; check E "/material/E: must be > 0" "$tmp/e.json"
mutate 'd["material"]["poisson"] = 0.7' "$tmp/nu.json"; check poisson "/material/poisson" "$tmp/nu.json"
mutate 'd["material"]["density"] = 0' "$tmp/rho.json"; check density "/material/density" "$tmp/rho.json"
mutate 'd["lattice"]["l0"] = -0.001' "$tmp/l0.json"; check l0 "/lattice/l0: must be > 0" "$tmp/l0.json"
mutate 'd["lattice"]["boxes"] = []' "$tmp/empty.json"; check empty "no particle" "$tmp/empty.json"
mutate 'd["loads"][0]["region"] = {"point": [9, 9, 9]}' "$tmp/load.json"; check load_region "/loads/0/region: selects no particle" "$tmp/load.json"
mutate 'd["constraints"][0]["region"] = {"point": [9, 9, 9]}' "$tmp/con.json"; check constraint_region "/constraints/0/region: selects no particle" "$tmp/con.json"
mutate 'd["solver"]["alpha"] = 3.0' "$tmp/alpha.json"; check unstable_alpha "/solver/alpha" "$tmp/alpha.json"
mutate 'del d["constraints"]' "$tmp/free.json"; check no_constraints "/constraints: no particle is constrained" "$tmp/free.json"
# form finding: the domain format's checks, and a run that cannot start
check_ff() {  # name, expected message part, json file
  local name=$1 expect=$2 file=$3 out=$tmp/ff-$1
  "$hmps" formfind "$file" --out "$out" --quiet >"$tmp/stdout" 2>"$tmp/stderr"
  local code=$?
  if [ $code -ne 2 ]; then echo "FAIL ff_$name: exit $code, expected 2"; fail=1; fi
  if ! grep -qF -- "$expect" "$tmp/stderr"; then
    echo "FAIL ff_$name: stderr lacks '$expect':"; cat "$tmp/stderr"; fail=1
  fi
  if [ -e "$out" ]; then echo "FAIL ff_$name: output folder created"; fail=1; fi
  [ $fail -eq 0 ] && echo "ok   ff_$name: $(head -c 160 "$tmp/stderr")"
}
mutate_ff() {
  python3 - "$data/small_domain.json" "$2" <<PY
import json, sys
d = json.load(open(sys.argv[1]))
$1
json.dump(d, open(sys.argv[2], "w"))
PY
}
mutate_ff 'd["form_finding"]["evolution_speed"] = 0.1' "$tmp/ff1.json"; check_ff unknown_key "/form_finding/evolution_speed: unknown key" "$tmp/ff1.json"
mutate_ff 'd["form_finding"]["target_volume_fraction"] = 1.5' "$tmp/ff2.json"; check_ff volume "/form_finding/target_volume_fraction: must lie in (0, 1]" "$tmp/ff2.json"
mutate_ff 'd["form_finding"]["analysis"] = "quadratic"' "$tmp/ff3.json"; check_ff analysis "/form_finding/analysis" "$tmp/ff3.json"
mutate_ff 'del d["supports"]' "$tmp/ff4.json"; check_ff no_support "/supports: form finding needs a support" "$tmp/ff4.json"
mutate_ff 'd["form_finding"]["filter_radius"] = 0.01' "$tmp/ff5.json"; check_ff filter "/form_finding/filter_radius: must be at least l0" "$tmp/ff5.json"
mutate_ff 'd["form_finding"]["analysis_refinement"] = 5' "$tmp/ff5r.json"; check_ff refinement "/form_finding/analysis_refinement: must be 1, 2, 3 or 4" "$tmp/ff5r.json"
mutate_ff 'd["l0"] = 0.0125; d["form_finding"]["filter_radius"] = 0.0375; d["form_finding"]["analysis_refinement"] = 4' "$tmp/ff5s.json"; check_ff refinement_limit "/form_finding/analysis_refinement: the inner analysis would have" "$tmp/ff5s.json"
"$hmps" formfind --resume "$tmp/nowhere" >"$tmp/stdout" 2>"$tmp/stderr"
if [ $? -ne 2 ] || ! grep -qF "checkpoint" "$tmp/stderr"; then echo "FAIL ff_resume_missing"; cat "$tmp/stderr"; fail=1; else echo "ok   ff_resume_missing: $(head -c 160 "$tmp/stderr")"; fi

touch "$tmp/a_file"
check unwritable_out "cannot create output folder" "$data/small_cantilever.json" "$tmp/a_file/out"
# limits and malformed values beyond the JSON syntax
mutate 'd["lattice"]["l0"] = "@HUGE@"' "$tmp/huge.json"; sed -i 's/"@HUGE@"/-1e400/' "$tmp/huge.json"
check number_range "malformed JSON" "$tmp/huge.json"
check not_a_file "not a regular file" /dev/zero
"$hmps" analyze "$data/small_cantilever.json" --out "$tmp/out-threads" --threads 100000 >"$tmp/stdout" 2>"$tmp/stderr"
if [ $? -ne 2 ] || [ -e "$tmp/out-threads" ] || ! grep -qF -- "--threads" "$tmp/stderr"; then
  echo "FAIL threads: exit, output or message"; cat "$tmp/stderr"; fail=1
else echo "ok   threads: $(head -c 160 "$tmp/stderr")"; fi
for w in 0 1000000; do
  "$hmps" picture "$data/small_cantilever.json" --out "$tmp/p$w.png" --width $w >"$tmp/stdout" 2>"$tmp/stderr"
  if [ $? -ne 2 ] || [ -e "$tmp/p$w.png" ] || ! grep -qF -- "--width" "$tmp/stderr"; then
    echo "FAIL picture_width_$w"; cat "$tmp/stderr"; fail=1
  else echo "ok   picture_width_$w: $(head -c 160 "$tmp/stderr")"; fi
done
"$hmps" formfind "$data/small_domain.json" --out "$tmp/a_file" --quiet >"$tmp/stdout" 2>"$tmp/stderr"
if [ $? -ne 2 ] || ! grep -qF "names a file" "$tmp/stderr"; then
  echo "FAIL ff_out_is_a_file"; cat "$tmp/stderr"; fail=1
else echo "ok   ff_out_is_a_file: $(head -c 160 "$tmp/stderr")"; fi
mutate 'd["loads"][0]["force"] = [0, 0, 0]' "$tmp/zero.json"; check zero_load "/loads: every force is zero" "$tmp/zero.json"
mutate 'd["solver"]["max_steps"] = 4294967297' "$tmp/bigint.json"; check big_integer "/solver/max_steps: expected a non-negative integer" "$tmp/bigint.json"
mutate_ff 'd["load_cases"][0]["loads"][0]["force"] = [0, 0, 0]' "$tmp/ff6.json"; check_ff zero_load "/load_cases/0: every force of the load case is zero" "$tmp/ff6.json"
mutate_ff 'd["form_finding"]["max_iterations"] = 4294967297' "$tmp/ff7.json"; check_ff big_integer "/form_finding/max_iterations: expected a non-negative integer" "$tmp/ff7.json"
# duplicate keys, the particle limit, rigid-body motions, non-finite STL vertices, CLI ranges
printf '{"name": "a", "name": "b"}' > "$tmp/dupkey.json"; check duplicate_key "/name: duplicate key" "$tmp/dupkey.json"
sed 's/"l0": 0.125/"l0": 0.125, "l0": 0.25/' "$data/small_domain.json" > "$tmp/ffdup.json"; check_ff duplicate_key "/l0: duplicate key" "$tmp/ffdup.json"
mutate_ff 'd["l0"] = 1e-4' "$tmp/fftiny.json"; check_ff particle_limit "/l0: the domain would have up to" "$tmp/fftiny.json"
mutate_ff 'd["bodies"][0]["box"]["max"] = [1e30, 1, 1]' "$tmp/ffhuge.json"; check_ff huge_box "--max-particles" "$tmp/ffhuge.json"
mutate_ff 'd["bodies"].append({"name": "s", "box": {"min": [0, 0, 0], "max": [1, 1, 1]}}); d["bodies"][1] = {"name": "ball", "sphere": {"center": [0, 0, 0], "radius": 1e4}}' "$tmp/ffball.json"; check_ff huge_sphere "/l0: the domain would have up to" "$tmp/ffball.json"
mutate_ff 'd["supports"][0]["fix"] = ["z"]' "$tmp/ffrigid.json"; check_ff rigid_motion "/supports: the supports leave a rigid-body motion" "$tmp/ffrigid.json"
printf 'solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e999 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n' > "$tmp/inf.stl"
mutate_ff 'd["bodies"].append({"name": "s", "stl": "inf.stl"})' "$tmp/ffinf.json"; check_ff stl_not_finite "/bodies/1/stl" "$tmp/ffinf.json"
mutate_ff 'd["bodies"].append({"name": "s", "stl": "/dev/zero"})' "$tmp/ffzero.json"; check_ff stl_not_a_file "not a regular file" "$tmp/ffzero.json"
"$hmps" voxelize "$data/small_domain.json" --out "$tmp/vox-limit" --max-particles 100 >"$tmp/stdout" 2>"$tmp/stderr"
if [ $? -ne 2 ] || [ -e "$tmp/vox-limit" ] || ! grep -qF -- "--max-particles" "$tmp/stderr"; then
  echo "FAIL voxelize_max_particles"; cat "$tmp/stderr"; fail=1
else echo "ok   voxelize_max_particles: $(head -c 160 "$tmp/stderr")"; fi
for args in "mesh $tmp/nowhere --out $tmp/m.stl --l0 -1" "mesh $tmp/nowhere --out $tmp/m.stl --smooth -1" "buckle $data/small_cantilever.json --out $tmp/bk --modes 0"; do
  # shellcheck disable=SC2086
  "$hmps" $args >"$tmp/stdout" 2>"$tmp/stderr"
  code=$?
  if [ $code -ne 2 ] || [ -e "$tmp/m.stl" ] || [ -e "$tmp/bk" ] || ! grep -qF "not in range" "$tmp/stderr"; then
    echo "FAIL cli_range ($args): exit $code"; cat "$tmp/stderr"; fail=1
  else echo "ok   cli_range ($args): $(head -c 120 "$tmp/stderr")"; fi
done
# a resume after the domain was edited is refused; unedited (only re-indented) it continues
cp "$data/small_domain.json" "$tmp/resume.json"
"$hmps" formfind "$tmp/resume.json" --out "$tmp/ff-resume" --quiet --stop-after 2 >"$tmp/stdout" 2>"$tmp/stderr"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); json.dump(d, open(sys.argv[1], 'w'), indent=3)" "$tmp/resume.json"
"$hmps" formfind --resume "$tmp/ff-resume" --quiet --stop-after 1 >"$tmp/stdout" 2>"$tmp/stderr"
code=$?
if [ $code -ne 130 ] && [ $code -ne 0 ] && [ $code -ne 1 ]; then echo "FAIL resume_reindented: exit $code"; cat "$tmp/stderr"; fail=1
else echo "ok   resume_reindented: exit $code"; fi
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); d['load_cases'][0]['loads'][0]['force'][2] *= 1000; json.dump(d, open(sys.argv[1], 'w'))" "$tmp/resume.json"
"$hmps" formfind --resume "$tmp/ff-resume" --quiet >"$tmp/stdout" 2>"$tmp/stderr"
if [ $? -ne 2 ] || ! grep -qF "was changed since the run" "$tmp/stderr"; then echo "FAIL resume_edited"; cat "$tmp/stderr"; fail=1
else echo "ok   resume_edited: $(head -c 160 "$tmp/stderr")"; fi
exit $fail
