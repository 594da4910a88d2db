// libFuzzer target for label maps end to end: any bytes, read as a .nii file, are either
// refused with IoError or give a label map whose non-zero voxels are repaired into a ball whose
// voxel surface and surface net pass check_mesh. Nothing else may escape, and nothing may crash.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cald/core/check.h"
#include "cald/core/errors.h"
#include "cald/io/volume_io.h"
#include "cald/volume/surface_nets.h"
#include "cald/volume/topology_repair.h"
#include "cald/volume/voxel_surface.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // libnifti reads by file name.
    char name[] = "/tmp/cald_fuzz_volume_XXXXXX.nii";
    const int fd = mkstemps(name, 4);
    if (fd < 0) return 0;
    if (write(fd, data, size) != static_cast<ssize_t>(size)) {
        close(fd);
        unlink(name);
        return 0;
    }
    close(fd);
    cald::LoadedLabelMap loaded;
    try {
        loaded = cald::read_label_map(name);
    } catch (const cald::IoError&) {
        unlink(name);
        return 0;
    }
    unlink(name);
    const cald::LabelMap& map = loaded.map;
    if (map.grid.num_voxels() > 32 * 32 * 32) return 0;  // keep each run short
    cald::BinaryMask mask{map.grid, std::vector<std::uint8_t>(map.labels.size(), 0)};
    bool any = false;
    for (std::size_t v = 0; v < map.labels.size(); ++v)
        if (map.labels[v] != 0) mask.inside[v] = 1, any = true;
    if (!any) return 0;
    const cald::TopologyRepairResult repaired = cald::repair_topology(mask);
    if (repaired.report.after.components != 1 || repaired.report.after.handles != 0 ||
        repaired.report.after.cavities != 0)
        std::abort();
    cald::VoxelSurface surface;
    try {
        surface = cald::voxel_surface(repaired.mask);
    } catch (const cald::InvalidArgumentError&) {
        return 0;  // a singular affine: no voxel has volume
    }
    if (!cald::check_mesh(surface.mesh).can_map_to_sphere) std::abort();
    if (!cald::check_mesh(cald::surface_nets(surface, repaired.mask.grid)).can_map_to_sphere)
        std::abort();
    return 0;
}
