/*
 * Runs a sensor-count stream through the evaluator via the C ABI, as C early-warning firmware
 * would: static storage (no heap), one drft_push per sample, frames drained after every sample.
 *
 *   replay TABLE.drft COUNTS.txt FRAMES.bin deck|ground BRIDGE_HZ [RATE_HZ]
 *
 * COUNTS.txt: one integer per line (`generator device replay ... --counts COUNTS.txt` writes it, with
 * the same sensor defaults as drft_default_config(): 1e-4 m/s2 per count, 392266 counts full
 * scale). Prints the alarm timeline (time, level, SI, p_f) and writes the frame stream, which
 * `generator device decode FRAMES.bin` turns into JSON lines. Exit status 0 ok, 1 usage, 2 I/O, 3 a
 * refused table or configuration.
 *
 * Build (see .ci/e2e-ffi.sh):
 *   cargo build -p firmware_ffi --release
 *   gcc -std=c11 -Wall -Wextra -Werror -O2 -I firmware_core/ffi/include \
 *       firmware_core/ffi/examples/replay.c target/release/libfirmware_ffi.a -lpthread -ldl -lm -o replay
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware_ffi.h"

static _Alignas(16) uint8_t storage[32768];
static uint8_t table[4096];

static const char *LEVEL[3] = {"normal", "caution", "stop"};

int main(int argc, char **argv) {
  if (argc < 6) {
    fprintf(stderr, "usage: %s TABLE.drft COUNTS.txt FRAMES.bin deck|ground BRIDGE_HZ [RATE_HZ]\n", argv[0]);
    return 1;
  }
  FILE *ft = fopen(argv[1], "rb");
  if (!ft) {
    perror(argv[1]);
    return 2;
  }
  size_t table_len = fread(table, 1, sizeof table, ft);
  fclose(ft);

  DrftConfig cfg = drft_default_config();
  cfg.mode = strcmp(argv[4], "ground") == 0 ? DRFT_MODE_GROUND : DRFT_MODE_DECK;
  cfg.n_bridges = 1;
  cfg.bridge_freq_hz[0] = atof(argv[5]);
  if (argc > 6) {
    cfg.rate_hz = atof(argv[6]);
  }
  if (drft_storage_size() > sizeof storage || drft_storage_align() > 16) {
    fprintf(stderr, "storage: need %zu bytes aligned to %zu\n", drft_storage_size(), drft_storage_align());
    return 3;
  }
  DrftEvaluator *ev = NULL;
  int32_t rc = drft_init(storage, sizeof storage, table, table_len, &cfg, &ev);
  if (rc != 0) {
    fprintf(stderr, "drft_init: %s (%d)\n", drft_error_text(rc), rc);
    return 3;
  }

  FILE *fc = fopen(argv[2], "r");
  FILE *ff = fopen(argv[3], "wb");
  if (!fc || !ff) {
    perror(!fc ? argv[2] : argv[3]);
    return 2;
  }
  uint8_t frame[DRFT_MAX_FRAME];
  long raw;
  uint8_t level = 0, faults = 0;
  size_t n_frames = 0;
  printf("%9s  %-8s %10s %8s  faults\n", "time_s", "level", "SI_m", "p_f");
  while (fscanf(fc, "%ld", &raw) == 1) {
    DrftOutput o = drft_push(ev, (int32_t)raw);
    if (o.level != level || o.faults != faults) {
      DrftStatus s;
      if (drft_status(ev, 0, &s) == 0) {
        /* s.sample is the index of the next sample: this one is s.sample - 1 */
        printf("%9.2f  %-8s %10.5f %8.4f  0x%02x\n", (double)(s.sample - 1) / cfg.rate_hz,
               LEVEL[o.level % 3], (double)s.si_m, (double)s.p_f, o.faults);
      }
      level = o.level;
      faults = o.faults;
    }
    for (;;) {
      size_t n = 0;
      int32_t k = drft_next_frame(ev, frame, sizeof frame, &n);
      if (k < 0) {
        fprintf(stderr, "drft_next_frame: %s\n", drft_error_text(k));
        return 3;
      }
      if (k == 0) {
        break;
      }
      fwrite(frame, 1, n, ff);
      n_frames++;
    }
  }
  fclose(fc);
  fclose(ff);
  printf("%llu samples, %zu frames, %u dropped\n", (unsigned long long)drft_sample_index(ev), n_frames,
         drft_dropped_messages(ev));
  return 0;
}
