#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "cald/core/errors.h"
#include "cald/core/shapes.h"
#include "cald/io/mesh_io.h"
#include "support/read_error.h"
#include "support/test_data.h"

namespace cald {
namespace {

LoadedMesh read_gii(const std::string& bytes) {
    return read_mesh_from_memory(bytes, MeshFormat::gifti, "x.gii");
}

/// The message of the IoError that reading `bytes` throws; checks it names the reader, the
/// source and a line.
std::string io_error(const std::string& bytes) {
    const std::string what = test::read_error(bytes, MeshFormat::gifti, "x.gii");
    EXPECT_EQ(what.rfind("read_gifti: x.gii: line ", 0), 0u) << what;
    return what;
}

void expect_io_error(const std::string& bytes, const std::string& fragment) {
    const std::string what = io_error(bytes);
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

std::string base64(const std::string& bytes) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        std::uint32_t block = 0;
        const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
        for (std::size_t k = 0; k < 3; ++k) {
            block = (block << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
        }
        for (std::size_t k = 0; k < 4; ++k) {
            out += k <= n ? table[(block >> (18 - 6 * k)) & 63] : '=';
        }
    }
    return out;
}

template <class T>
std::string raw(const std::vector<T>& values, std::endian order) {
    std::string out;
    for (T v : values) {
        char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        if (order != std::endian::native) std::reverse(b, b + sizeof(T));
        out.append(b, sizeof(T));
    }
    return out;
}

struct Array {
    std::string intent;
    std::string type;
    std::string dims;  // attributes: Dimensionality and DimN
    std::string encoding;
    std::string data;
    std::string extra;  // more attributes
};

std::string gifti_xml(const std::vector<Array>& arrays, int count = -1) {
    std::string out =
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<!DOCTYPE GIFTI SYSTEM \"http://gifti.projects.nitrc.org/gifti.dtd\">\n"
        "<GIFTI Version=\"1.0\" NumberOfDataArrays=\"" +
        std::to_string(count < 0 ? static_cast<int>(arrays.size()) : count) +
        "\">\n <MetaData/>\n <LabelTable/>\n";
    for (const Array& a : arrays) {
        out += " <DataArray Intent=\"" + a.intent + "\" DataType=\"" + a.type + "\" " + a.dims +
               " Encoding=\"" + a.encoding + "\" " + a.extra + ">\n  <Data>" + a.data +
               "</Data>\n </DataArray>\n";
    }
    return out + "</GIFTI>\n";
}

const std::string row_major = "ArrayIndexingOrder=\"RowMajorOrder\"";

Array ascii_points(const std::string& data, const std::string& dims = "Dim0=\"4\" Dim1=\"3\"") {
    return {"NIFTI_INTENT_POINTSET",
            "NIFTI_TYPE_FLOAT32",
            "Dimensionality=\"2\" " + dims,
            "ASCII",
            data,
            row_major};
}
Array ascii_triangles(const std::string& data, const std::string& dims = "Dim0=\"4\" Dim1=\"3\"") {
    return {"NIFTI_INTENT_TRIANGLE",
            "NIFTI_TYPE_INT32",
            "Dimensionality=\"2\" " + dims,
            "ASCII",
            data,
            row_major};
}

const std::string tetra_xyz = "\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
const std::string tetra_faces = "\n0 2 1\n0 1 3\n0 3 2\n1 2 3\n";

TEST(GiftiTest, ReadsAsciiSurface) {
    const LoadedMesh m =
        read_gii(gifti_xml({ascii_points(tetra_xyz), ascii_triangles(tetra_faces)}));
    EXPECT_EQ(m.mesh.num_vertices(), 4);
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 2, 1));
    EXPECT_EQ(m.mesh.V(3, 2), 1.0);
    EXPECT_EQ(m.info.format, MeshFormat::gifti);
    EXPECT_TRUE(m.info.notes.empty());
}

TEST(GiftiTest, ReadsBase64InEitherByteOrderAndWithLineBreaks) {
    const std::vector<float> xyz = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1.5f};
    const std::vector<std::int32_t> faces = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    for (const auto order : {std::endian::little, std::endian::big}) {
        const std::string endian = std::string("Endian=\"") +
                                   (order == std::endian::little ? "LittleEndian" : "BigEndian") +
                                   "\" " + row_major;
        std::string points = base64(raw(xyz, order));
        points.insert(16, "\n   ");  // writers may wrap long base64 lines
        const LoadedMesh m = read_gii(gifti_xml(
            {{"NIFTI_INTENT_POINTSET", "NIFTI_TYPE_FLOAT32",
              "Dimensionality=\"2\" Dim0=\"4\" Dim1=\"3\"", "Base64Binary", points, endian},
             {"NIFTI_INTENT_TRIANGLE", "NIFTI_TYPE_INT32",
              "Dimensionality=\"2\" Dim0=\"4\" Dim1=\"3\"", "Base64Binary",
              base64(raw(faces, order)), endian}}));
        EXPECT_EQ(m.mesh.num_faces(), 4);
        EXPECT_EQ(m.mesh.V(3, 2), 1.5);
        EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(1, 2, 3));
    }
}

TEST(GiftiTest, ColumnMajorArraysAreTransposed) {
    Array points = ascii_points("0 1 0 0  0 0 1 0  0 0 0 1");
    Array triangles = ascii_triangles("0 0 0 1  2 1 3 2  1 3 2 3");
    points.extra = triangles.extra = "ArrayIndexingOrder=\"ColumnMajorOrder\"";
    const LoadedMesh m = read_gii(gifti_xml({points, triangles}));
    EXPECT_EQ(m.mesh.V.row(1), Eigen::RowVector3d(1, 0, 0));
    EXPECT_EQ(m.mesh.V.row(3), Eigen::RowVector3d(0, 0, 1));
    EXPECT_EQ(m.mesh.F.row(0), Eigen::RowVector3i(0, 2, 1));
    EXPECT_EQ(m.mesh.F.row(3), Eigen::RowVector3i(1, 2, 3));
}

TEST(GiftiTest, MissingIndexingOrderIsReadRowMajorWithANote) {
    Array points = ascii_points(tetra_xyz);
    points.extra.clear();
    const LoadedMesh m = read_gii(gifti_xml({points, ascii_triangles(tetra_faces)}));
    EXPECT_EQ(m.mesh.V(1, 0), 1.0);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_NE(m.info.notes[0].find("RowMajorOrder"), std::string::npos);
}

TEST(GiftiTest, OtherArraysAreSkippedWithANote) {
    const Array curvature = {"NIFTI_INTENT_SHAPE",
                             "NIFTI_TYPE_FLOAT32",
                             "Dimensionality=\"1\" Dim0=\"4\"",
                             "ASCII",
                             "0.5 1 2 3",
                             row_major};
    const LoadedMesh m =
        read_gii(gifti_xml({curvature, ascii_triangles(tetra_faces), ascii_points(tetra_xyz)}));
    EXPECT_EQ(m.mesh.num_faces(), 4);
    EXPECT_EQ(m.mesh.V(1, 0), 1.0);
    ASSERT_EQ(m.info.notes.size(), 1u);
    EXPECT_NE(m.info.notes[0].find("1 other DataArrays"), std::string::npos);
}

TEST(GiftiTest, RoundTripIsExact) {
    for (const TriMesh& mesh : {icosphere(2), cube(2), tetrahedron()}) {
        const std::string bytes = write_mesh_to_memory(mesh, MeshFormat::gifti);
        const LoadedMesh back = read_gii(bytes);
        EXPECT_EQ(back.mesh.V, mesh.V);
        EXPECT_EQ(back.mesh.F, mesh.F);
        EXPECT_TRUE(back.info.notes.empty());
    }
}

TEST(GiftiTest, WriterIsDeterministicFloat64GzipRowMajor) {
    const std::string a = write_mesh_to_memory(icosphere(1), MeshFormat::gifti);
    const std::string b = write_mesh_to_memory(icosphere(1), MeshFormat::gifti);
    EXPECT_EQ(a, b);
    EXPECT_NE(a.find("NIFTI_TYPE_FLOAT64"), std::string::npos);
    EXPECT_NE(a.find("NIFTI_INTENT_TRIANGLE"), std::string::npos);
    EXPECT_NE(a.find("GZipBase64Binary"), std::string::npos);
    EXPECT_NE(a.find("RowMajorOrder"), std::string::npos);
    EXPECT_NE(a.find("NumberOfDataArrays=\"2\""), std::string::npos);
}

TEST(GiftiTest, WritingAnEmptyMeshIsRefused) {
    EXPECT_THROW((void)write_mesh_to_memory(TriMesh{}, MeshFormat::gifti), IoError);
}

TEST(GiftiTest, WriteMeshWritesAFileThatReadsBack) {
    test::TempDir dir;
    write_mesh(dir / "s.surf.gii", icosphere(1));
    const LoadedMesh back = read_mesh(dir / "s.surf.gii");
    EXPECT_EQ(back.mesh.V, icosphere(1).V);
}

TEST(GiftiTest, RealFilesMatchTheirOffTwins) {
    CALD_REQUIRE_SHARED_DATA();
    const auto root = *test::shared_data();
    for (const auto& [gii, off] :
         {std::pair{"fsaverage5_white_left.gii.gz", "med_fsaverage5_white_left_10242v.off"},
          std::pair{"fsaverage5_sphere_left.gii.gz", "med_fsaverage5_sphere_left_10242v.off"}}) {
        const LoadedMesh g = read_mesh(root / "formats" / gii);
        const LoadedMesh o = read_mesh(root / "meshes" / off);
        EXPECT_EQ(g.mesh.num_vertices(), 10242) << gii;
        EXPECT_EQ(g.mesh.num_faces(), 20480) << gii;
        EXPECT_TRUE(g.info.gzipped);
        ASSERT_EQ(g.mesh.V.rows(), o.mesh.V.rows());
        EXPECT_LT((g.mesh.V - o.mesh.V).cwiseAbs().maxCoeff(), 1e-4) << gii;
        EXPECT_EQ(g.mesh.F, o.mesh.F) << gii;
    }
}

TEST(GiftiTest, EmptyAndGarbageAreRefused) {
    expect_io_error("", "empty");
    expect_io_error("OFF\n3 1 0\n", "text before the GIFTI element");
    expect_io_error("<?xml version=\"1.0\"?>\n<html><body/></html>\n",
                    "expected the root element <GIFTI>");
    expect_io_error("<GIFTI NumberOfDataArrays=\"0\">", "<GIFTI> is not closed");
    expect_io_error("<GIFTI NumberOfDataArrays=\"0\"></GIFTI>", "no DataArray with Intent");
}

TEST(GiftiTest, MissingTriangleArrayIsRefused) {
    expect_io_error(gifti_xml({ascii_points(tetra_xyz)}),
                    "no DataArray with Intent NIFTI_INTENT_TRIANGLE");
    expect_io_error(gifti_xml({ascii_triangles(tetra_faces)}),
                    "no DataArray with Intent NIFTI_INTENT_POINTSET");
}

TEST(GiftiTest, WrongDimensionsOrTypesNameTheArray) {
    expect_io_error(gifti_xml({ascii_points("0 0 0 0 1 0 0 0", "Dim0=\"2\" Dim1=\"4\""),
                               ascii_triangles(tetra_faces)}),
                    "line 6: DataArray 0 (NIFTI_INTENT_POINTSET) has dimensions 2 x 4");
    Array faces = ascii_triangles(tetra_faces);
    faces.type = "NIFTI_TYPE_FLOAT32";
    expect_io_error(gifti_xml({ascii_points(tetra_xyz), faces}),
                    "DataArray 1 (NIFTI_INTENT_TRIANGLE) has DataType NIFTI_TYPE_FLOAT32; "
                    "expected NIFTI_TYPE_INT32");
    Array points = ascii_points(tetra_xyz);
    points.type = "NIFTI_TYPE_INT16";
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}),
                    "expected NIFTI_TYPE_FLOAT32 or NIFTI_TYPE_FLOAT64");
    points.type = "NIFTI_TYPE_QUATERNION";
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}),
                    "DataArray 0: DataType is 'NIFTI_TYPE_QUATERNION'");
}

TEST(GiftiTest, HugeDimensionsFailWithoutAllocating) {
    const std::string base = write_mesh_to_memory(tetrahedron(), MeshFormat::gifti);
    const auto with_dim0 = [&](const std::string& value) {
        std::string bytes = base;
        const std::size_t at = bytes.find("Dim0=\"4\"");
        bytes.replace(at, 8, "Dim0=\"" + value + "\"");
        return bytes;
    };
    expect_io_error(with_dim0("4000000000"), "DataArray 0: Dim0 is '4000000000'");
    expect_io_error(with_dim0("2000000000"), "more than 1073741824 bytes");
    expect_io_error(with_dim0("1000000"), "compressed bytes cannot hold the 24000000 bytes");
    // Within what the compressed bytes could hold: libgiftiio finds the shortfall.
    expect_io_error(with_dim0("40"), "libgiftiio: uncompressed buf");
}

TEST(GiftiTest, ShortOrLongDataIsRefused) {
    expect_io_error(
        gifti_xml({ascii_points("0 0 0 1 0 0 0 1 0 0 0"), ascii_triangles(tetra_faces)}),
        "DataArray 0: <Data> holds 11 values, but the dimensions say 12");
    expect_io_error(gifti_xml({ascii_points(tetra_xyz + " 5"), ascii_triangles(tetra_faces)}),
                    "more than the 12 values");
    const std::vector<float> xyz(11, 0.f);
    expect_io_error(gifti_xml({{"NIFTI_INTENT_POINTSET", "NIFTI_TYPE_FLOAT32",
                                "Dimensionality=\"2\" Dim0=\"4\" Dim1=\"3\"", "Base64Binary",
                                base64(raw(xyz, std::endian::little)), "Endian=\"LittleEndian\""},
                               ascii_triangles(tetra_faces)}),
                    "<Data> holds 44 bytes, but the dimensions and DataType say 48");
    expect_io_error(
        gifti_xml({ascii_points("0 0 0 1 0 0 0 1 0 0 0 x"), ascii_triangles(tetra_faces)}),
        "'x' is not a FLOAT32 value");
    expect_io_error(
        gifti_xml({ascii_points(tetra_xyz), ascii_triangles("0 2 1 0 1 3 0 3 2 1 2 4294967296")}),
        "is not a INT32 value");
}

TEST(GiftiTest, BadBase64IsRefused) {
    Array points = {"NIFTI_INTENT_POINTSET",
                    "NIFTI_TYPE_FLOAT32",
                    "Dimensionality=\"2\" Dim0=\"4\" Dim1=\"3\"",
                    "Base64Binary",
                    base64(raw(std::vector<float>(12, 1.f), std::endian::little)),
                    "Endian=\"LittleEndian\""};
    const std::string good = points.data;
    points.data = good.substr(0, 10) + "*" + good.substr(11);
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}),
                    "'*' in <Data> is not base64");
    points.data = good.substr(0, good.size() - 1);
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}), "not a multiple of 4");
    points.data = good;
    points.extra.clear();
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}),
                    "Endian is missing; binary data needs LittleEndian or BigEndian");
}

TEST(GiftiTest, TruncationAtManyOffsetsIsRefused) {
    const std::string bytes = write_mesh_to_memory(tetrahedron(), MeshFormat::gifti);
    const std::size_t end = bytes.rfind("</GIFTI>");
    ASSERT_NE(end, std::string::npos);
    for (std::size_t n = 0; n < end + 8; n += (n < 200 || n + 120 > end) ? 1 : 13) {
        (void)io_error(bytes.substr(0, n));
    }
    EXPECT_EQ(read_gii(bytes.substr(0, end + 8)).mesh.num_faces(), 4);
}

TEST(GiftiTest, IndexOutOfRangeNamesTheFace) {
    expect_io_error(
        gifti_xml({ascii_points(tetra_xyz), ascii_triangles("0 2 1 0 1 9 0 3 2 1 2 3")}),
        "face 1 uses vertex 9, but the file has 4 vertices");
}

TEST(GiftiTest, MisplacedElementsAreRefusedBeforeLibgiftiioSeesThem) {
    // libgiftiio dereferences a missing DataArray for these.
    expect_io_error("<GIFTI NumberOfDataArrays=\"0\"><Data>0</Data></GIFTI>",
                    "<Data> inside <GIFTI>; it belongs in DataArray");
    expect_io_error("<GIFTI NumberOfDataArrays=\"0\"><LabelTable><MetaData/></LabelTable></GIFTI>",
                    "<MetaData> inside <LabelTable>; it belongs in GIFTI or DataArray");
    expect_io_error("<GIFTI NumberOfDataArrays=\"0\"><GIFTI/></GIFTI>", "<GIFTI> inside <GIFTI>");
    expect_io_error("<GIFTI NumberOfDataArrays=\"0\"><MetaData><MD></MetaData></GIFTI>",
                    "</MetaData> does not close <MD>");
    Array points = ascii_points(tetra_xyz);
    points.data = "0 0 0 1 0 0 <!-- half --> 0 1 0 0 0 1";
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}), "a comment inside <Data>");
}

TEST(GiftiTest, DeepNestingIsRefused) {
    std::string xml = "<GIFTI NumberOfDataArrays=\"0\">";
    for (int k = 0; k < 12; ++k) xml += "<x>";
    for (int k = 0; k < 12; ++k) xml += "</x>";
    expect_io_error(xml + "</GIFTI>", "nest deeper than 8");
}

TEST(GiftiTest, UnknownElementsAreIgnored) {
    std::string xml = gifti_xml({ascii_points(tetra_xyz), ascii_triangles(tetra_faces)});
    xml.insert(xml.find(" <MetaData/>"), "<Extension a=\"1\"><More>text</More></Extension>\n");
    EXPECT_EQ(read_gii(xml).mesh.num_faces(), 4);
}

TEST(GiftiTest, InputsThatCrashLibgiftiioAreRefusedFirst) {
    // Each of these makes libgiftiio 1.0.9 dereference a null pointer.
    expect_io_error("<GIFTI NumberOfDataArrays=\"0\"><Extension><Data/></Extension></GIFTI>",
                    "<Data> inside the unknown element <Extension>");
    expect_io_error(
        "<GIFTI NumberOfDataArrays=\"0\"><MetaData><MD><Name><![CDATA[a]]>\n</Name></MD>"
        "</MetaData></GIFTI>",
        "text after the CDATA section in <Name>");
    expect_io_error(
        "<GIFTI NumberOfDataArrays=\"0\"><MetaData><MD><Value><![CDATA[a]]><![CDATA[b]]>"
        "</Value></MD></MetaData></GIFTI>",
        "a second CDATA section in <Value>");
    expect_io_error(
        "<GIFTI NumberOfDataArrays=\"0\"><MetaData><MD><Name>a<x/>b</Name></MD></MetaData>"
        "</GIFTI>",
        "<x> inside <Name>, which holds only text");
    // And these make it leak.
    expect_io_error(
        "<GIFTI NumberOfDataArrays=\"0\"><MetaData><MD><Name>a</Name><Name>b</Name></MD>"
        "</MetaData></GIFTI>",
        "a second <Name> in <MD>");
    std::string xml = gifti_xml({ascii_points(tetra_xyz), ascii_triangles(tetra_faces)});
    xml.insert(xml.find("</DataArray>"), "<Data>0</Data>");
    expect_io_error(xml, "a second <Data> in <DataArray>");
}

TEST(GiftiTest, WhitespaceBeforeCdataIsFine) {
    std::string xml = gifti_xml({ascii_points(tetra_xyz), ascii_triangles(tetra_faces)});
    xml.replace(xml.find("<MetaData/>"), 11,
                "<MetaData>\n <MD>\n  <Name>\n   <![CDATA[UserName]]></Name>\n  "
                "<Value><![CDATA[me]]></Value>\n </MD>\n</MetaData>");
    EXPECT_EQ(read_gii(xml).mesh.num_faces(), 4);
}

TEST(GiftiTest, ExternalFilesAndInternalDtdsAreRefused) {
    Array points = ascii_points(tetra_xyz);
    points.extra += " ExternalFileName=\"/etc/passwd\" ExternalFileOffset=\"0\"";
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}),
                    "ExternalFileName '/etc/passwd': data in another file is not supported");
    points = ascii_points(tetra_xyz);
    points.encoding = "ExternalFileBinary";
    expect_io_error(gifti_xml({points, ascii_triangles(tetra_faces)}), "ExternalFileBinary");
    expect_io_error("<!DOCTYPE GIFTI [<!ENTITY a \"aaaa\">]>\n<GIFTI NumberOfDataArrays=\"0\"/>",
                    "internal subset");
}

TEST(GiftiTest, ArrayCountMustMatchTheHeader) {
    expect_io_error(gifti_xml({ascii_points(tetra_xyz), ascii_triangles(tetra_faces)}, 3),
                    "NumberOfDataArrays=\"3\", but the file has 2");
}

TEST(GiftiTest, LibgiftiioNeverPrintsAndItsXmlErrorsNameTheLine) {
    std::string xml = gifti_xml({ascii_points(tetra_xyz), ascii_triangles(tetra_faces)});
    // A control character: well-formed for the scan, not for expat.
    xml.replace(xml.find("<MetaData/>"), 11, "<MetaData><MD><Name>a\x01b</Name></MD></MetaData>");
    testing::internal::CaptureStderr();
    const std::string what = io_error(xml);
    const std::string printed = testing::internal::GetCapturedStderr();
    EXPECT_EQ(printed, "");
    EXPECT_NE(what.find("line 4: invalid XML (libgiftiio: not well-formed (invalid token))"),
              std::string::npos)
        << what;
}

TEST(GiftiTest, NonFiniteCoordinatesAreDataNotErrors) {
    const LoadedMesh m = read_gii(
        gifti_xml({ascii_points("nan 0 0 1 inf 0 0 1 0 0 0 1"), ascii_triangles(tetra_faces)}));
    EXPECT_FALSE(m.mesh.V.allFinite());
}

}  // namespace
}  // namespace cald
