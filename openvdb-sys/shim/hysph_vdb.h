/* hysph_vdb.h: a small C API over OpenVDB for hysph's VDB export.
 *
 * Every function catches all C++ exceptions. Functions returning a pointer return NULL on failure, functions
 * returning int return 0 on success and -1 on failure; hvdb_last_error() then gives the message (per thread,
 * valid until the next hvdb_ call on that thread). OpenVDB is initialised on the first call. */
#ifndef HYSPH_VDB_H
#define HYSPH_VDB_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* An owned grid (a shared pointer to an openvdb::GridBase). Free with hvdb_grid_free. */
typedef struct hvdb_grid hvdb_grid;

/* Grid classes of a float grid. */
enum hvdb_class { HVDB_LEVEL_SET = 0, HVDB_FOG_VOLUME = 1 };

/* File compression. */
enum hvdb_compression { HVDB_COMPRESS_NONE = 0, HVDB_COMPRESS_ZIP = 1, HVDB_COMPRESS_BLOSC = 2 };

/* The grid transform: a uniform voxel size and the world position of voxel (0, 0, 0). */
typedef struct hvdb_transform {
    double voxel_size;
    double origin[3];
} hvdb_transform;

/* The last error message of this thread ("" if none). */
const char *hvdb_last_error(void);

/* The OpenVDB library version, e.g. "10.0.1". */
const char *hvdb_library_version(void);

/* A float grid from n voxels: ijk holds 3n coordinates, values n values. A level set has background
 * half_width * voxel_size and is signed-flood-filled after the voxels are set; a fog volume has background 0
 * and ignores half_width. The voxels are set active, in order (a repeated ijk keeps its last value). */
hvdb_grid *hvdb_float_grid(const char *name, int grid_class, const hvdb_transform *xform, float half_width,
                           const int32_t *ijk, const float *values, size_t n);

/* A Vec3s grid (class unknown, background 0) from n voxels: ijk holds 3n coordinates, values 3n floats. */
hvdb_grid *hvdb_vec3_grid(const char *name, const hvdb_transform *xform, const int32_t *ijk, const float *values,
                          size_t n);

/* A narrow-band level set (half width in voxels) of the union of spheres of one radius (world units) around
 * n particles (positions: 3n floats, world units), by openvdb::tools::ParticlesToLevelSet, pruned. TBB uses at
 * most max_threads threads (0: no limit). Fails if the radius is under 1.5 voxels (OpenVDB would drop every
 * particle). */
hvdb_grid *hvdb_level_set_from_particles(const char *name, const hvdb_transform *xform, const float *positions,
                                         size_t n, double radius, float half_width, int max_threads);

/* The number of active voxels of a grid. */
uint64_t hvdb_grid_active_voxels(const hvdb_grid *grid);

/* Frees a grid (NULL is allowed). */
void hvdb_grid_free(hvdb_grid *grid);

/* Writes n grids to a file with openvdb::io::File (compression: enum hvdb_compression, the active mask
 * compression is always on). */
int hvdb_write(const char *path, const hvdb_grid *const *grids, size_t n, int compression);

#ifdef __cplusplus
}
#endif

#endif
