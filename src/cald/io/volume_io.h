#pragma once
// read_label_map / write_label_map: segmentations as NIfTI images (.nii, .nii.gz), through
// libnifti2, which reads NIfTI-1 and NIfTI-2 in either byte order.
//
// The affine that places voxel centres follows the NIfTI-1 rules (nifti1.h, "3 different
// methods"): the sform if sform_code > 0, else the qform if qform_code > 0, else diag(pixdim)
// ("method 1"). It goes into VoxelGrid::index_to_world in millimetres: files that state metres
// or microns are converted, files that state no unit are taken as millimetres (with a note).

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cald/volume/label_map.h"

namespace cald {

struct VolumeReadOptions {
    /// If set, voxels whose value (after scl_slope / scl_inter) is >= threshold become label 1
    /// and all others 0: for probability maps and float masks. If unset (the default), every
    /// value must be an integer within 1e-6, or the read fails naming the voxel. Must be finite.
    /// (libnifti2 reads NaN and infinite floats as 0, so they are background either way.)
    std::optional<double> threshold;
};

/// What the file said, besides the labels, for reports and for writing the result back.
struct VolumeInfo {
    std::string format;    ///< "NIfTI-1" or "NIfTI-2"
    bool gzipped = false;  ///< the bytes on disk are gzip-compressed (whatever the name)
    std::string datatype;  ///< as stored: "uint8", "int16", "float32", ...
    /// Voxel edge lengths in mm along i, j, k: the column norms of grid.index_to_world (equal to
    /// pixdim when the affine is the qform or pixdim itself).
    std::array<double, 3> spacing{0.0, 0.0, 0.0};
    std::string affine_source;  ///< "sform", "qform" or "pixdim (no sform or qform)"
    int sform_code = 0;         ///< as in the file (NIFTI_XFORM_*: 1 scanner, 2 aligned, ...)
    int qform_code = 0;
    std::vector<std::string> notes;  ///< anything else worth telling the user
};

struct LoadedLabelMap {
    LabelMap map;
    VolumeInfo info;
};

/// Reads a 3-D label map from a .nii or .nii.gz file (NIfTI-1 or NIfTI-2, one file, either
/// byte order). Integer datatypes (int8 to uint64) and float32 / float64 are read; scl_slope and
/// scl_inter are applied when the slope is not 0.
/// \throw InvalidArgumentError if options.threshold is set and not finite
/// \throw IoError naming the path and the problem: no such file, a name other than .nii /
///        .nii.gz, not a NIfTI header, a .hdr/.img header, a complex / RGB / float128 / bit
///        datatype, a zero or negative dimension, more than one volume (dim[4..7]), a
///        non-positive or non-finite pixdim where the affine uses it, a non-finite or singular
///        affine, a file shorter than its header says (truncated), a value that is not an
///        integer (naming the voxel (i, j, k) and the value; pass a threshold) or that is
///        outside the int32 range
[[nodiscard]] LoadedLabelMap read_label_map(const std::filesystem::path& path,
                                            const VolumeReadOptions& options = {});

struct VolumeWriteOptions {
    /// Store the labels as uint8 when every one is in [0, 255] (what masks usually are, and
    /// a quarter of the size); false stores int32 always. Maps with other labels are int32.
    bool smallest_datatype = true;
    /// The sform_code and qform_code written: 1 scanner-anatomical (the default), 2 aligned to
    /// another image, 3 Talairach, 4 MNI-152, 5 another template. To keep the meaning of a
    /// source image's space, pass its VolumeInfo::sform_code (if > 0). Must be in [1, 5].
    int xform_code = 1;
    /// Write NIfTI-2 (540-byte header, 64-bit sizes, double-precision affine) instead of
    /// NIfTI-1, which stores the sform as float32 and cannot hold a side above 32767 voxels.
    bool nifti2 = false;
};

/// Writes a label map as a one-file NIfTI image, gzip-compressed if the name ends in ".nii.gz"
/// (else ".nii"). The sform is grid.index_to_world (float32 in NIfTI-1: exact to about 1e-7
/// relative); the qform is the nearest rotation with voxel sizes and handedness
/// (nifti_dmat44_to_quatern), the same matrix unless the affine shears; pixdim are the voxel
/// sizes; units mm; intent NIFTI_INTENT_LABEL. Written atomically: to a hidden temporary file
/// in the same folder, renamed into place once complete.
/// \throw InvalidArgumentError if a side is below 1, the label count is not the voxel count,
///        the affine is not finite, not affine (last row) or singular, or xform_code is out of
///        range
/// \throw IoError naming the path if the name is not .nii / .nii.gz, a side exceeds 32767 in
///        NIfTI-1, or the file cannot be written
void write_label_map(const std::filesystem::path& path, const LabelMap& map,
                     const VolumeWriteOptions& options = {});

}  // namespace cald
