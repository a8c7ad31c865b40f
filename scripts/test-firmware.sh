#!/usr/bin/env bash
# Runs the example firmware (firmware/cortex-m) on three Cortex-M boards under QEMU and
# checks that each prints, bit for bit, what the same walk-to-trot run prints on the host:
#   lm3s6965evb  Cortex-M3   thumbv7m-none-eabi                        f64 in software
#   mps2-an386   Cortex-M4F  thumbv7em-none-eabihf, target-cpu=cortex-m4  f64 in software
#   mps2-an500   Cortex-M7   thumbv7em-none-eabihf, target-cpu=cortex-m7  f64 in the FPU
# and prints each board's flash, RAM, painted stack peak and instructions per step (QEMU's
# -icount shift=0; the method is in BENCHMARKS.md). Installs what is missing: the two
# rustup targets, and Debian's qemu-system-arm (apt-get, as root or through sudo).
set -euo pipefail
cd "$(dirname "$0")/.."
FW=firmware/cortex-m
OUT=$FW/target/test-firmware
START=$SECONDS

if command -v rustup >/dev/null 2>&1; then
  for t in thumbv7m-none-eabi thumbv7em-none-eabihf; do
    rustup target list --installed | grep -qx "$t" || rustup target add "$t"
  done
fi
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  SUDO=()
  [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null 2>&1 && SUDO=(sudo)
  if command -v apt-get >/dev/null 2>&1 && { [ "$(id -u)" -eq 0 ] || [ ${#SUDO[@]} -gt 0 ]; }; then
    echo "== apt-get install qemu-system-arm (the firmware test)"
    "${SUDO[@]}" apt-get update -qq
    "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm >/dev/null
  fi
fi
# llvm-size and llvm-objdump: Debian's llvm, or rustup's llvm-tools component.
LLVM_BIN=
if ! command -v llvm-size >/dev/null 2>&1 || ! command -v llvm-objdump >/dev/null 2>&1; then
  if command -v rustup >/dev/null 2>&1; then
    rustup component list --installed | grep -q '^llvm-tools' || rustup component add llvm-tools
    LLVM_BIN="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/"
  fi
fi
MISSING=()
command -v qemu-system-arm >/dev/null 2>&1 \
  || MISSING+=("qemu-system-arm (Debian: apt-get install qemu-system-arm)")
for t in llvm-size llvm-objdump; do
  command -v "$LLVM_BIN$t" >/dev/null 2>&1 || MISSING+=("$t (Debian's llvm, or rustup's llvm-tools)")
done
for t in thumbv7m-none-eabi thumbv7em-none-eabihf; do
  [ -d "$(rustc --print target-libdir --target "$t" 2>/dev/null)" ] \
    || MISSING+=("the $t target (rustup target add $t)")
done
if [ ${#MISSING[@]} -gt 0 ]; then
  printf 'scripts/test-firmware.sh: missing: %s\n' "$(IFS=';'; echo "${MISSING[*]}" | sed 's/;/; /g')" >&2
  exit 1
fi

# The host reference, the Cortex-M3 and the Cortex-M7 in one cargo run (their rustflags
# are firmware/cortex-m/.cargo/config.toml's); the Cortex-M4F is the same thumbv7em target
# with another CPU, so it builds in a target directory of its own.
HOST=$(rustc -vV | sed -n 's/^host: //p')
# RUSTFLAGS from the environment would replace the config's target-cpu (cargo takes one
# source of flags), and the "M7" would quietly do f64 in software.
unset RUSTFLAGS CARGO_ENCODED_RUSTFLAGS
echo "== cargo build firmware/cortex-m (host reference, thumbv7m, thumbv7em + cortex-m7)"
(cd $FW && cargo build --release --locked --quiet \
  --target "$HOST" --target thumbv7m-none-eabi --target thumbv7em-none-eabihf)
echo "== cargo build firmware/cortex-m (thumbv7em + cortex-m4)"
(cd $FW && CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS="-C target-cpu=cortex-m4" \
  cargo build --release --locked --quiet --target thumbv7em-none-eabihf --target-dir target/cortex-m4)
BIN=quadgait-firmware
ELF_M3=$FW/target/thumbv7m-none-eabi/release/$BIN
ELF_M4=$FW/target/cortex-m4/thumbv7em-none-eabihf/release/$BIN
ELF_M7=$FW/target/thumbv7em-none-eabihf/release/$BIN

rm -rf "$OUT" && mkdir -p "$OUT"
FAIL=0
fail() { echo "FAIL: $*" >&2; FAIL=1; }

"$FW/target/$HOST/release/$BIN" >"$OUT/host.txt"
# The host run itself: 16 lines, ending in trot after one walk -> trot switch.
[ "$(wc -l <"$OUT/host.txt")" -eq 16 ] || fail "host: $(wc -l <"$OUT/host.txt") lines, not 16"
grep -qx 'steps 3000' "$OUT/host.txt" || fail "host: not 3000 steps"
grep -qx 'gait 1 trot' "$OUT/host.txt" || fail "host: does not end in trot"
grep -q '^switch walk -> trot after step ' "$OUT/host.txt" || fail "host: no walk -> trot switch"
grep -qx 'switches 1' "$OUT/host.txt" || fail "host: not exactly one switch"

# f64 in software on the M3 and M4F (calls to the compiler's __aeabi_d* routines), in
# the FPU on the M7 (vmul.f64 and no call to __aeabi_dmul). --mattr lets LLVM 14's
# objdump decode the FPv5 instructions (newer ones read the ELF's attributes).
for cpu in M3 M4 M7; do
  elf=ELF_$cpu
  "${LLVM_BIN}llvm-objdump" -d --no-show-raw-insn --mattr=+fp-armv8d16 "${!elf}" >"$OUT/$cpu.dis"
done
grep -q 'bl.*<__aeabi_dmul>' "$OUT/M3.dis" || fail "M3: no call to __aeabi_dmul"
grep -q 'bl.*<__aeabi_dmul>' "$OUT/M4.dis" || fail "M4F: no call to __aeabi_dmul"
grep -q 'vmul\.f64' "$OUT/M7.dis" || fail "M7: no vmul.f64"
if grep -q 'bl.*<__aeabi_dmul>' "$OUT/M7.dis"; then fail "M7: calls __aeabi_dmul"; fi

ROWS=()
for board in "lm3s6965evb Cortex-M3 $ELF_M3" "mps2-an386 Cortex-M4F $ELF_M4" \
  "mps2-an500 Cortex-M7 $ELF_M7"; do
  set -- $board
  machine=$1 cpu=$2 elf=$3
  echo "== qemu-system-arm -machine $machine ($cpu)"
  rc=0
  timeout 60 qemu-system-arm -machine "$machine" -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" \
    >"$OUT/$machine.txt" 2>"$OUT/$machine.err" || rc=$?
  grep '^#' "$OUT/$machine.err" || true
  [ "$rc" -eq 0 ] || { fail "$machine: exit status $rc"; cat "$OUT/$machine.err" >&2; }
  if diff -u "$OUT/host.txt" "$OUT/$machine.txt" >"$OUT/$machine.diff"; then
    echo "   output equals the host's ($(wc -l <"$OUT/host.txt") lines)"
  else
    fail "$machine: output differs from the host's"; cat "$OUT/$machine.diff" >&2
  fi
  read -r text data bss < <("${LLVM_BIN}llvm-size" "$elf" | awk 'NR == 2 {print $1, $2, $3}')
  stack=$(sed -n 's/^# stack peak: \([0-9]*\) bytes$/\1/p' "$OUT/$machine.err")
  walk=$(sed -n 's/^# instructions per step.* walk \([0-9]*\) .*/\1/p' "$OUT/$machine.err")
  trot=$(sed -n 's/^# instructions per step.* trot \([0-9]*\)$/\1/p' "$OUT/$machine.err")
  [ -n "$stack" ] && [ -n "$walk" ] && [ -n "$trot" ] || fail "$machine: no measurements"
  ROWS+=("| $machine | $cpu | $((text + data)) | $((data + bss)) + ${stack:-?} | ${walk:-?} | ${trot:-?} |")
done

echo "== firmware/cortex-m under QEMU $(qemu-system-arm --version | sed -n '1s/.*version \([^ ]*\).*/\1/p')"
echo "| board | CPU | flash, bytes | RAM: static + stack peak, bytes | instructions per walk step | per trot step |"
echo "| --- | --- | ---: | ---: | ---: | ---: |"
printf '%s\n' "${ROWS[@]}"
echo "($((SECONDS - START)) s)"
[ "$FAIL" -eq 0 ] || { echo "scripts/test-firmware.sh: FAILED" >&2; exit 1; }
echo "scripts/test-firmware.sh: 3 boards equal the host bit for bit"
