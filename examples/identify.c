/* mpuface from C: open (or create) a gallery, enroll scans, identify a probe.
 *
 *   identify_c GALLERY PROBE SUBJECT=SCAN...
 *
 * Enrolls each SCAN file as SUBJECT, then prints the probe's best candidates. Every call's status
 * is checked; on failure the program prints the status name and mpuface_last_error() and exits 1.
 * Build it against the installed package: see CMakeLists.txt here. */
#include <mpuface/mpuface.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failed(mpuface_status status, const char* what) {
  if (status == MPUFACE_OK) return 0;
  fprintf(stderr, "%s: %s: %s\n", what, mpuface_status_name(status), mpuface_last_error());
  return 1;
}

int main(int argc, char** argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: %s GALLERY PROBE SUBJECT=SCAN...\n", argv[0]);
    return 2;
  }
  printf("mpuface %s\n", mpuface_version());
  mpuface_settings settings;
  mpuface_settings_init(&settings);
  mpuface_engine* engine = NULL;
  if (failed(mpuface_open(argv[1], &settings, &engine), argv[1])) return 1;

  int rc = 0;
  for (int i = 3; i < argc && rc == 0; ++i) {
    char* eq = strchr(argv[i], '=');
    if (eq == NULL || eq == argv[i]) {
      fprintf(stderr, "'%s' is not SUBJECT=SCAN\n", argv[i]);
      rc = 2;
      break;
    }
    *eq = '\0'; /* argv[i] is now the subject, eq + 1 the scan */
    int64_t template_id = 0;
    if (failed(mpuface_enroll_file(engine, argv[i], eq + 1, &template_id), eq + 1)) {
      rc = 1;
    } else {
      printf("enrolled %s as %s: template %lld\n", eq + 1, argv[i], (long long)template_id);
    }
  }

  mpuface_identify_result* result = NULL;
  if (rc == 0 && failed(mpuface_identify_file(engine, argv[2], 5, &result), argv[2])) rc = 1;
  if (rc == 0) {
    printf("%s: %zu candidates from %zu templates in %.1f ms\n", argv[2], result->count,
           result->templates, result->total_ms);
    for (size_t i = 0; i < result->count; ++i) {
      const mpuface_candidate* c = &result->candidates[i];
      printf("%3zu. %-12s score %.4f  mse %.4f mm^2  inliers %.3f  template %lld\n", c->rank,
             c->subject, c->score, c->mse_mm2, c->inlier_fraction, (long long)c->template_id);
    }
  }
  mpuface_identify_result_free(result); /* NULL is fine */

  mpuface_stats stats;
  if (rc == 0 && failed(mpuface_stats_get(engine, &stats), "stats")) rc = 1;
  if (rc == 0) printf("gallery: %zu subjects, %zu templates\n", stats.subjects, stats.templates);
  mpuface_close(engine);
  return rc;
}
