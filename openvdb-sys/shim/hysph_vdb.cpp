// hysph_vdb.cpp: the C API of hysph_vdb.h over OpenVDB. No C++ exception leaves an extern "C" function.

#include "hysph_vdb.h"

#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <tbb/global_control.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

struct hvdb_grid {
    openvdb::GridBase::Ptr ptr;
};

namespace {

thread_local std::string last_error;

void init() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

// Runs f, turning any exception into last_error; returns whether f succeeded.
template <typename F>
bool guarded(F &&f) {
    last_error.clear();
    try {
        init();
        f();
        return true;
    } catch (const std::exception &e) {
        last_error = e.what();
        if (last_error.empty()) last_error = "OpenVDB: unknown error";
    } catch (...) {
        last_error = "OpenVDB: unknown C++ exception";
    }
    return false;
}

void require(bool ok, const char *message) {
    if (!ok) throw std::invalid_argument(message);
}

openvdb::math::Transform::Ptr make_transform(const hvdb_transform *xform) {
    require(xform != nullptr, "transform is null");
    const double v = xform->voxel_size;
    require(std::isfinite(v) && v > 0.0, "voxel size must be finite and positive");
    for (double o : xform->origin) require(std::isfinite(o), "origin must be finite");
    auto t = openvdb::math::Transform::createLinearTransform(v);
    t->postTranslate(openvdb::Vec3d(xform->origin[0], xform->origin[1], xform->origin[2]));
    return t;
}

void check_voxels(const char *name, const int32_t *ijk, const void *values, size_t n) {
    require(name != nullptr, "grid name is null");
    require(n == 0 || (ijk != nullptr && values != nullptr), "voxel arrays are null");
}

openvdb::Coord coord(const int32_t *ijk, size_t i) {
    return openvdb::Coord(ijk[3 * i], ijk[3 * i + 1], ijk[3 * i + 2]);
}

hvdb_grid *wrap(openvdb::GridBase::Ptr p) { return new hvdb_grid{std::move(p)}; }

// The particle list interface of tools::ParticlesToLevelSet over a flat xyz array.
struct Particles {
    using PosType = openvdb::Vec3R;
    const float *xyz;
    size_t n;
    size_t size() const { return n; }
    void getPos(size_t i, openvdb::Vec3R &p) const { p = openvdb::Vec3R(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]); }
};

}  // namespace

extern "C" {

const char *hvdb_last_error(void) { return last_error.c_str(); }

const char *hvdb_library_version(void) { return OPENVDB_LIBRARY_VERSION_STRING; }

hvdb_grid *hvdb_float_grid(const char *name, int grid_class, const hvdb_transform *xform, float half_width,
                           const int32_t *ijk, const float *values, size_t n) {
    hvdb_grid *out = nullptr;
    guarded([&] {
        check_voxels(name, ijk, values, n);
        auto t = make_transform(xform);
        openvdb::FloatGrid::Ptr grid;
        if (grid_class == HVDB_LEVEL_SET) {
            require(std::isfinite(half_width) && half_width > 0.0f, "half width must be finite and positive");
            grid = openvdb::FloatGrid::create(float(half_width * xform->voxel_size));
            grid->setGridClass(openvdb::GRID_LEVEL_SET);
        } else if (grid_class == HVDB_FOG_VOLUME) {
            grid = openvdb::FloatGrid::create(0.0f);
            grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        } else {
            throw std::invalid_argument("unknown grid class");
        }
        grid->setName(name);
        grid->setTransform(t);
        auto acc = grid->getAccessor();
        for (size_t i = 0; i < n; ++i) acc.setValueOn(coord(ijk, i), values[i]);
        if (grid_class == HVDB_LEVEL_SET) openvdb::tools::signedFloodFill(grid->tree(), /*threaded=*/false);
        out = wrap(grid);
    });
    return out;
}

hvdb_grid *hvdb_vec3_grid(const char *name, const hvdb_transform *xform, const int32_t *ijk, const float *values,
                          size_t n) {
    hvdb_grid *out = nullptr;
    guarded([&] {
        check_voxels(name, ijk, values, n);
        auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        grid->setName(name);
        grid->setTransform(make_transform(xform));
        grid->setGridClass(openvdb::GRID_UNKNOWN);
        auto acc = grid->getAccessor();
        for (size_t i = 0; i < n; ++i) {
            acc.setValueOn(coord(ijk, i), openvdb::Vec3s(values[3 * i], values[3 * i + 1], values[3 * i + 2]));
        }
        out = wrap(grid);
    });
    return out;
}

hvdb_grid *hvdb_level_set_from_particles(const char *name, const hvdb_transform *xform, const float *positions,
                                         size_t n, double radius, float half_width, int max_threads) {
    hvdb_grid *out = nullptr;
    guarded([&] {
        require(name != nullptr, "grid name is null");
        require(n == 0 || positions != nullptr, "positions are null");
        require(std::isfinite(half_width) && half_width > 0.0f, "half width must be finite and positive");
        require(std::isfinite(radius) && radius > 0.0, "radius must be finite and positive");
        auto t = make_transform(xform);
        const double voxels = radius / xform->voxel_size;
        if (voxels < 1.5) {
            throw std::invalid_argument("particle radius " + std::to_string(radius) + " is " +
                                        std::to_string(voxels) +
                                        " voxels; ParticlesToLevelSet needs at least 1.5 voxels");
        }
        auto grid = openvdb::FloatGrid::create(float(half_width * xform->voxel_size));
        grid->setGridClass(openvdb::GRID_LEVEL_SET);
        grid->setName(name);
        grid->setTransform(t);

        std::unique_ptr<tbb::global_control> limit;
        if (max_threads > 0) {
            limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                          size_t(max_threads));
        }
        openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
        raster.setRmax(std::max(raster.getRmax(), voxels));
        raster.rasterizeSpheres(Particles{positions, n}, radius);
        raster.finalize(/*prune=*/true);
        if (raster.ignoredParticles()) {
            throw std::runtime_error("ParticlesToLevelSet ignored " +
                                     std::to_string(raster.getMinCount() + raster.getMaxCount()) + " particles");
        }
        out = wrap(grid);
    });
    return out;
}

uint64_t hvdb_grid_active_voxels(const hvdb_grid *grid) {
    uint64_t count = 0;
    guarded([&] {
        require(grid != nullptr, "grid is null");
        count = grid->ptr->activeVoxelCount();
    });
    return count;
}

void hvdb_grid_free(hvdb_grid *grid) { delete grid; }

int hvdb_write(const char *path, const hvdb_grid *const *grids, size_t n, int compression) {
    const bool ok = guarded([&] {
        require(path != nullptr, "path is null");
        require(n == 0 || grids != nullptr, "grid array is null");
        openvdb::GridCPtrVec list;
        for (size_t i = 0; i < n; ++i) {
            require(grids[i] != nullptr, "a grid is null");
            list.push_back(grids[i]->ptr);
        }
        uint32_t flags = openvdb::io::COMPRESS_ACTIVE_MASK;
        switch (compression) {
            case HVDB_COMPRESS_NONE: break;
            case HVDB_COMPRESS_ZIP: flags |= openvdb::io::COMPRESS_ZIP; break;
            case HVDB_COMPRESS_BLOSC:
                require(openvdb::io::Archive::hasBloscCompression(), "this OpenVDB was built without Blosc");
                flags |= openvdb::io::COMPRESS_BLOSC;
                break;
            default: throw std::invalid_argument("unknown compression");
        }
        openvdb::io::File file(path);
        file.setCompression(flags);
        file.write(list);
        file.close();
    });
    return ok ? 0 : -1;
}

}  // extern "C"
