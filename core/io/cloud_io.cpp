#include "core/io/cloud_io.hpp"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/io/pcd_format.hpp"
#include "core/io/ply_format.hpp"

namespace posetriage::core::io {

namespace {

enum class CloudFormat { ply, pcd };

CloudFormat format_of(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  if (ext == ".ply") return CloudFormat::ply;
  if (ext == ".pcd") return CloudFormat::pcd;
  throw InputError(path, "unsupported point cloud format '" + ext + "' (expected .ply or .pcd)");
}

// PCL reports its own failures on the console; ours carry the file name instead.
void quiet_pcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

// PCL refuses to write a cloud without points; an empty cloud is still a valid file.
void write_empty(const std::string& path, CloudFormat format) {
  std::ofstream out(path, std::ios::binary);
  if (format == CloudFormat::ply) {
    out << "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n";
  } else {
    out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
           "TYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\n"
           "DATA ascii\n";
  }
  if (!out.flush()) throw InputError(path, "cannot write point cloud");
}

}  // namespace

geometry::PointCloud read_point_cloud(const std::string& path) {
  const CloudFormat format = format_of(path);
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "no such point cloud file");
  // Both formats through the project's strict readers (PCL's overflow on some malformed files).
  geometry::PointCloud cloud;
  cloud.points =
      format == CloudFormat::ply ? read_ply(path).vertices : parse_pcd(read_file_bytes(path), path);
  return cloud;
}

void write_point_cloud(const std::string& path, const geometry::PointCloud& cloud, bool ascii) {
  const CloudFormat format = format_of(path);
  quiet_pcl();
  pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
  pcl_cloud.reserve(cloud.size());
  bool dense = true;
  for (const auto& p : cloud.points) {
    pcl_cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                      static_cast<float>(p.z())));
    dense = dense && p.allFinite();
  }
  pcl_cloud.width = static_cast<std::uint32_t>(cloud.size());
  pcl_cloud.height = 1;
  pcl_cloud.is_dense = dense;

  // Write beside the target, then rename: readers never see a partial file.
  const std::string partial = path + ".partial";
  std::error_code ec;
  int status = 0;
  try {
    if (cloud.empty()) {
      write_empty(partial, format);
    } else {
      status = format == CloudFormat::ply ? pcl::io::savePLYFile(partial, pcl_cloud, !ascii)
                                          : pcl::io::savePCDFile(partial, pcl_cloud, !ascii);
    }
  } catch (const std::exception&) {  // PCL throws pcl::IOException for some failures
    status = -1;
  }
  if (status < 0) {
    std::filesystem::remove(partial, ec);
    throw InputError(path, "cannot write point cloud");
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    std::filesystem::remove(partial, ec);
    throw InputError(path, "cannot move point cloud into place: " + ec.message());
  }
}

std::string lowercase_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool ply_has_faces(const std::string& path) {
  try {
    return ply_declared_faces(path) > 0;
  } catch (const InputError&) {
    return false;  // not a readable PLY header: the reader that takes the file says why
  }
}

}  // namespace posetriage::core::io
