/* The C ABI of mpuface, over the C++ Engine (mpuface/engine.hpp): the same calls,
 * status codes and thread safety. Every function returns a status; no exception and no abort
 * crosses it. Strings returned by the library stay valid until the object that holds them is
 * freed (results) or, for mpuface_last_error, until the calling thread's next mpuface call.
 *
 *   mpuface_settings s;
 *   mpuface_settings_init(&s);
 *   mpuface_engine* e = NULL;
 *   if (mpuface_open("gallery.db", &s, &e) != MPUFACE_OK) puts(mpuface_last_error());
 *   int64_t id;
 *   mpuface_enroll_file(e, "alice", "alice.ply", &id);
 *   mpuface_identify_result* r = NULL;
 *   mpuface_identify_file(e, "probe.ply", 10, &r);
 *   ... r->candidates[0].subject, r->candidates[0].score ...
 *   mpuface_identify_result_free(r);
 *   mpuface_close(e);
 */
#ifndef MPUFACE_MPUFACE_H
#define MPUFACE_MPUFACE_H

#include <stddef.h>
#include <stdint.h>

#if defined(__GNUC__)
#define MPUFACE_API __attribute__((visibility("default")))
#else
#define MPUFACE_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The values of mpuface::StatusCode. */
typedef enum mpuface_status {
  MPUFACE_OK = 0,
  MPUFACE_REFUSED_INPUT = 1,
  MPUFACE_NO_LANDMARKS = 2,
  MPUFACE_NOT_FOUND = 3,
  MPUFACE_CORRUPT_GALLERY = 4,
  MPUFACE_DEVICE_ERROR = 5,
  MPUFACE_INVALID_ARGUMENT = 6,
  MPUFACE_IO_ERROR = 7,
  MPUFACE_INTERNAL = 8
} mpuface_status;

typedef struct mpuface_engine mpuface_engine;

/* mpuface::EngineSettings; fill with mpuface_settings_init, then change fields. struct_size
 * (set by mpuface_settings_init to the sizeof the caller was compiled with) tells the library
 * which fields the caller has: later versions only append fields, and read none past
 * struct_size, so a program built against this header keeps working with a newer library. */
typedef struct mpuface_settings {
  size_t struct_size;      /* sizeof(mpuface_settings); set by mpuface_settings_init */
  const char* matcher;     /* "adaptive" (default), "adaptive-cpu", "kdtree", ... */
  const char* device;      /* OpenCL device spec; NULL or "" = default */
  int threads;             /* OpenMP threads of the CPU matchers; 0 = default */
  int create;              /* non-zero: create the gallery file when missing (default 1) */
  double verify_threshold; /* score in [0, 1] (default 0.80) */
  size_t max_points;       /* scans with more points are refused (default 2,000,000) */
  size_t max_batch;        /* probes per matching batch (default 64) */
  double batch_window_ms;  /* extra wait for a batch to fill (default 0) */
  size_t rerank;           /* cascade: templates matched in full (default 32; 0 = all) */
  size_t max_preparations; /* scans prepared at once (default 0 = the hardware threads) */
} mpuface_settings;

typedef struct mpuface_candidate {
  size_t rank; /* 1 = best */
  const char* subject;
  int64_t template_id;
  double score; /* [0, 1], higher = more similar */
  double mse_mm2;
  double inlier_fraction;
} mpuface_candidate;

/* mpuface::AcquisitionQuality (mpuface/quality.hpp): how far a result can be trusted, from the
 * scan the library prepared. weak is non-zero when the face frame did not come from the HK
 * landmark detector (fallback_used) or noise_mm is above 1.0 (the measurements: quality.hpp):
 * the result is an answer, but a less reliable one (a caller may ask for another capture).
 * struct_size versions it as it does mpuface_settings: later versions only append fields. */
typedef struct mpuface_quality {
  size_t struct_size;          /* sizeof(mpuface_quality) of the side that allocated it */
  const char* landmark_method; /* "hk", "fallback" (symmetry), "reference" (mean face); static */
  double landmark_confidence;  /* 0..1 */
  int fallback_used;           /* landmark_method is "fallback" or "reference" */
  int face_located;            /* the landmark-free face search found the face */
  double location_confidence;  /* 0..1 (0 when not found) */
  double spacing_mm;           /* median distance to the nearest other point */
  double depth_step_mm;        /* median step between distinct depths; 0 = not quantised */
  double noise_mm;             /* RMS distance to the local plane of 12 neighbours */
  size_t points;               /* of the scan as given */
  int weak;
} mpuface_quality;

typedef struct mpuface_identify_result {
  size_t count; /* candidates, descending score */
  mpuface_candidate* candidates;
  size_t templates;               /* templates matched */
  size_t batch_probes;            /* probes in the batch this one was matched in */
  double total_ms;                /* the whole call */
  double prepare_ms;              /* probe preparation (cleaning, landmarks, crop) */
  double queue_ms;                /* waiting for the batch to start */
  double match_ms;                /* the batch's matching */
  const mpuface_quality* quality; /* the probe's; in this result's memory, freed with it */
  /* Appended in 0.2 (the library allocates the result, so older callers read the fields above
   * only). The open-set decision: the first candidate is the probe's mate when decision_score
   * >= decision_threshold (the gallery's calibrated threshold where calibrated is non-zero,
   * else the settings' verify_threshold); NaN without candidates. */
  int mate_found;
  double decision_score;
  double decision_threshold;
  int calibrated;
  size_t frames; /* frames the probe was matched in (more than 1 where its frame was uncertain) */
} mpuface_identify_result;

/* The caller allocates it, so it cannot grow without breaking programs built against this
 * header: the probe's quality is mpuface_last_quality's. */
typedef struct mpuface_verify_result {
  double score;
  double threshold;
  int accepted; /* score >= threshold */
  int64_t template_id;
  double total_ms;
} mpuface_verify_result;

typedef struct mpuface_stats {
  size_t subjects, templates;
  uint64_t enrolls, removes, identifies, verifies, batches, batched_probes, failures;
} mpuface_stats;

MPUFACE_API const char* mpuface_version(void);
MPUFACE_API const char* mpuface_status_name(mpuface_status status);
/* The message of this thread's last failed call ("" when none). */
MPUFACE_API const char* mpuface_last_error(void);

MPUFACE_API void mpuface_settings_init(mpuface_settings* settings);
/* settings may be NULL (the defaults). On failure *out is NULL. */
MPUFACE_API mpuface_status mpuface_open(const char* gallery_path, const mpuface_settings* settings,
                                        mpuface_engine** out);
MPUFACE_API void mpuface_close(mpuface_engine* engine); /* NULL is fine */

/* Scans: a file (format by extension, else content), bytes in memory (format "ply", "obj",
 * "off", "wrl", "abs", "xyz", or NULL / "" to tell by content), or bare arrays of n points
 * (x, y, z in mm, 3n floats) with optional unit normals (3n floats or NULL). */
MPUFACE_API mpuface_status mpuface_enroll_file(mpuface_engine* engine, const char* subject,
                                               const char* path, int64_t* template_id);
MPUFACE_API mpuface_status mpuface_enroll_bytes(mpuface_engine* engine, const char* subject,
                                                const void* bytes, size_t size, const char* format,
                                                int64_t* template_id);
MPUFACE_API mpuface_status mpuface_enroll_points(mpuface_engine* engine, const char* subject,
                                                 const float* xyz, const float* normals, size_t n,
                                                 int64_t* template_id);
/* removed may be NULL. */
MPUFACE_API mpuface_status mpuface_remove(mpuface_engine* engine, const char* subject,
                                          size_t* removed);

/* k = 0: every subject. Free *out with mpuface_identify_result_free. */
MPUFACE_API mpuface_status mpuface_identify_file(mpuface_engine* engine, const char* path, size_t k,
                                                 mpuface_identify_result** out);
MPUFACE_API mpuface_status mpuface_identify_bytes(mpuface_engine* engine, const void* bytes,
                                                  size_t size, const char* format, size_t k,
                                                  mpuface_identify_result** out);
MPUFACE_API mpuface_status mpuface_identify_points(mpuface_engine* engine, const float* xyz,
                                                   const float* normals, size_t n, size_t k,
                                                   mpuface_identify_result** out);
MPUFACE_API void mpuface_identify_result_free(mpuface_identify_result* result);

MPUFACE_API mpuface_status mpuface_verify_file(mpuface_engine* engine, const char* subject,
                                               const char* path, mpuface_verify_result* out);
MPUFACE_API mpuface_status mpuface_verify_bytes(mpuface_engine* engine, const char* subject,
                                                const void* bytes, size_t size, const char* format,
                                                mpuface_verify_result* out);

/* The quality of the scan that this thread's last enroll, identify or verify call prepared. Set
 * out->struct_size = sizeof *out first: the library fills no more than that and sets struct_size
 * to what it filled. MPUFACE_NOT_FOUND when that call failed or there was none. */
MPUFACE_API mpuface_status mpuface_last_quality(mpuface_quality* out);

MPUFACE_API mpuface_status mpuface_stats_get(const mpuface_engine* engine, mpuface_stats* out);
/* Every template's checksum and decoding (Engine::check, the CLI's `gallery check`): MPUFACE_OK,
 * or MPUFACE_CORRUPT_GALLERY with the problems in mpuface_last_error(). */
MPUFACE_API mpuface_status mpuface_check(const mpuface_engine* engine);

#ifdef __cplusplus
}
#endif

#endif /* MPUFACE_MPUFACE_H */
