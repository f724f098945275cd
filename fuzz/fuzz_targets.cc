#include "fuzz/fuzz_targets.h"

#include <array>

namespace mgso::fuzz {

std::span<const FuzzTarget> AllFuzzTargets() {
  static constexpr std::array kTargets = {
      FuzzTarget{"camera_txt", FuzzCameraTxt},
      FuzzTarget{"euroc_sensor", FuzzEurocSensor},
      FuzzTarget{"euroc_csv", FuzzEurocCsv},
      FuzzTarget{"tum_list", FuzzTumList},
      FuzzTarget{"replica_traj", FuzzReplicaTraj},
      FuzzTarget{"trajectory", FuzzTrajectory},
      FuzzTarget{"dso_times", FuzzDsoTimes},
      FuzzTarget{"splat_ply", FuzzSplatPly},
      FuzzTarget{"point_cloud_ply", FuzzPointCloudPly},
      FuzzTarget{"config_yaml", FuzzConfigYaml},
      FuzzTarget{"option_override", FuzzOptionOverride},
      FuzzTarget{"zip_archive", FuzzZipArchive},
      FuzzTarget{"image_decode", FuzzImageDecode},
  };
  return kTargets;
}

}  // namespace mgso::fuzz
