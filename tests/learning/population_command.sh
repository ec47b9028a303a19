#!/usr/bin/env bash
# train.population = 3: three member trainings (seeds S, S+1000, S+2000), two
# at a time; policy.pt is the member whose best check ranks first (fewest
# lost, then the lowest p_x), member 1 is the training without a population
# bit for bit, a stopped population resumes, and a population without quality
# checks is refused by name.
set -euo pipefail
recoil=$1 scenario=$2
out=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$out"' EXIT
pid=
small=(--seed 3 --set scenario.envs=16 --set scenario.threads=1 --set timing.episode_steps=200
       --set 'train.hidden_sizes=[16, 16]' --set train.horizon_steps=64 --set train.minibatch_size=512
       --set train.epochs=3 --set train.stop_at_p_x_m=0 --set train.quality_every=1 --set train.quality_episodes=2)
"$recoil" train "$scenario" --out "$out/pop" "${small[@]}" --set train.population=3 --set train.population_parallel=2 \
  > "$out/pop.txt" 2> "$out/pop.err"
cat "$out/pop.txt"
grep -q 'a population of 3 members, 2 at a time' "$out/pop.err"
csv="$out/pop/population.csv"
test "$(head -1 "$csv" | cut -d, -f1-11,19-20)" = "member,seed,outcome,best_epoch,lost,aim_error_deg,off_aim,p_x_m,p_norm_m,worst_aim_error_deg,target_ratio,wall_s,chosen"
test "$(tail -n +2 "$csv" | cut -d, -f1-3 | tr '\n' ' ')" = "1,3,trained 2,1003,trained 3,2003,trained "
test "$(tail -n +2 "$csv" | awk -F, '$20 == 1' | wc -l)" -eq 1
# The chosen member is the first by (lost, p_x), computed here from the rows.
expected=$(tail -n +2 "$csv" | sort -t, -k5,5n -k8,8g -k1,1n | head -1 | cut -d, -f1)
chosen=$(tail -n +2 "$csv" | awk -F, '$20 == 1 { print $1 }')
test "$chosen" = "$expected" || { echo "chose member $chosen, expected $expected"; cat "$csv"; exit 1; }
# Its files are the population's.
cmp "$out/pop/policy.pt" "$out/pop/member_$chosen/policy.pt"
cmp "$out/pop/train_log.csv" "$out/pop/member_$chosen/train_log.csv"
grep -q "policy.pt is member $chosen's" "$out/pop.txt"
# Each member's best check in the csv is the one its folder records.
for k in 1 2 3; do
  epoch=$(awk -F, -v k=$k 'NR > 1 && $1 == k { print $4 }' "$csv")
  grep -q "^epoch = $epoch$" "$out/pop/member_$k/policy_quality_best.toml"
done
# Member 1 is the training without a population: the same policy file and log (but the timings).
"$recoil" train "$scenario" --out "$out/plain" "${small[@]}" > /dev/null 2>&1
cmp "$out/plain/policy.pt" "$out/pop/member_1/policy.pt"
cmp <(cut -d, -f1,2,4-11 "$out/plain/train_log.csv") <(cut -d, -f1,2,4-11 "$out/pop/member_1/train_log.csv")
# Members 2 and 3 are other trainings.
if cmp -s "$out/pop/member_1/policy.pt" "$out/pop/member_2/policy.pt"; then echo "members 1 and 2 identical"; exit 1; fi
# The same command again without --resume is refused before anything is touched, as a single training is.
set +e
msg=$("$recoil" train "$scenario" --out "$out/pop" "${small[@]}" --set train.population=3 2>&1)
rc=$?
set -e
test "$rc" -eq 1
grep -q 'member_1/checkpoint.pt exists: pass --resume to continue that population' <<<"$msg"
test -s "$out/pop/policy.pt" && test -s "$out/pop/member_1/policy.pt"
# --resume on a finished population keeps every member and chooses the same.
before=$(md5sum < "$out/pop/policy.pt")
"$recoil" train "$scenario" --out "$out/pop" "${small[@]}" --set train.population=3 --resume > /dev/null 2> "$out/again.err"
test "$(grep -c 'already done' "$out/again.err")" -eq 3
test "$(md5sum < "$out/pop/policy.pt")" = "$before"
# --resume with more epochs carries every member on, as a single training's --resume does.
"$recoil" train "$scenario" --out "$out/pop" "${small[@]}" --set train.population=3 --set train.epochs=4 --resume \
  > /dev/null 2> "$out/more.err" || { cat "$out/more.err" "$out"/pop/member_1/train.log | grep -v "epoch [0-9]*/" | tail -20; exit 1; }
test "$(grep -c 'already done' "$out/more.err")" -eq 0
for k in 1 2 3; do test "$(tail -1 "$out/pop/member_$k/train_log.csv" | cut -d, -f1)" -eq 4; done
test -s "$out/pop/policy.pt"
# SIGTERM: the running members checkpoint, the population exits 4 without policy.pt; --resume finishes it.
long=("${small[@]}" --set train.epochs=100000 --set train.quality_every=5 --set train.population=2
      --set train.population_parallel=2)
"$recoil" train "$scenario" --out "$out/stopped" "${long[@]}" > /dev/null 2> "$out/stopped.err" &
pid=$!
for _ in $(seq 1 600); do
  [ "$(grep -c 'epoch 2/' "$out/stopped/member_1/train.log" "$out/stopped/member_2/train.log" 2>/dev/null | \
       awk -F: '{ s += ($2 > 0) } END { print s + 0 }')" -eq 2 ] && break
  sleep 0.1
done
grep -q 'epoch 2/' "$out/stopped/member_1/train.log" && grep -q 'epoch 2/' "$out/stopped/member_2/train.log" ||
  { echo "the two members did not both reach epoch 2 in 60 s"; exit 1; }
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
pid=
test "$status" -eq 4 || { echo "exit $status after SIGTERM, expected 4"; cat "$out/stopped.err"; exit 1; }
grep -q 'population interrupted' "$out/stopped.err"
test ! -e "$out/stopped/policy.pt"
test -s "$out/stopped/member_1/checkpoint.pt" && test -s "$out/stopped/member_2/checkpoint.pt"
last_epoch() { tail -1 "$out/stopped/member_$1/train_log.csv" | cut -d, -f1; }
later=$(( $(last_epoch 1) > $(last_epoch 2) ? $(last_epoch 1) : $(last_epoch 2) ))
end=$(( (later / 5 + 1) * 5 ))  # a check at the last epoch, whichever member stopped later
"$recoil" train "$scenario" --out "$out/stopped" "${long[@]}" --set train.epochs=$end \
  --resume > /dev/null 2> "$out/resumed.err" || { cat "$out/resumed.err" "$out"/stopped/member_*/train.log; exit 1; }
test -s "$out/stopped/policy.pt"
test "$(last_epoch 1)" -eq "$end" && test "$(last_epoch 2)" -eq "$end"
# A stop that reaches every process (scancel, a cgroup kill): the population
# gets its SIGTERM and passes a stop on, then member 1 gets its own SIGTERM.
# The member must still checkpoint: had the population passed on a SIGTERM,
# the member's own would be its second and end it at once (its handler
# resets after the first). Epochs of 32 768 samples leave time for both
# signals inside one epoch.
slow=("${long[@]}" --set scenario.envs=256 --set train.horizon_steps=128)
"$recoil" train "$scenario" --out "$out/both" "${slow[@]}" > /dev/null 2> "$out/both.err" &
pid=$!
for _ in $(seq 1 600); do
  grep -q 'epoch 2/' "$out/both/member_1/train.log" 2>/dev/null && grep -q 'epoch 2/' "$out/both/member_2/train.log" &&
    break
  sleep 0.1
done
member=$(pgrep -f -- "--out $out/both/member_1( |$)" | head -1)
test -n "$member" || { echo "member 1 of the second population is not running"; exit 1; }
kill -TERM "$pid"
for _ in $(seq 1 200); do grep -q 'stopping after this epoch' "$out/both/member_1/train.log" && break; sleep 0.01; done
grep -q 'stopping after this epoch' "$out/both/member_1/train.log" || { echo "member 1 was not told to stop"; exit 1; }
kill -TERM "$member" || { echo "member 1 ended before its own SIGTERM: the test's epochs are too short"; exit 1; }
status=0
wait "$pid" || status=$?
pid=
test "$status" -eq 4 || { echo "exit $status after SIGTERM to all, expected 4"; cat "$out/both.err"; exit 1; }
for k in 1 2; do
  grep -q 'recoil train: interrupted after epoch' "$out/both/member_$k/train.log" ||
    { echo "member $k did not stop cleanly:"; tail -5 "$out/both/member_$k/train.log"; exit 1; }
  test -s "$out/both/member_$k/checkpoint.pt" || { echo "member $k left no checkpoint"; exit 1; }
done
# Without quality checks nothing ranks the members: one line naming the key, exit 1.
set +e
msg=$("$recoil" train "$scenario" --out "$out/refused" "${small[@]}" --set train.population=2 \
  --set train.quality_scenario= 2>&1)
rc=$?
set -e
test "$rc" -eq 1
grep -q 'train.population: needs train.quality_scenario' <<<"$msg"
test ! -e "$out/refused"
echo ok
