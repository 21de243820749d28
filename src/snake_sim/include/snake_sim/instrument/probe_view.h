/**
 * @file probe_view.h
 * @brief From the true probe pose against the scene's specimen to what the array sees: the 2-D acoustic scene of
 *        snake_ut's forward model (defects projected into the probe's x-z imaging plane, surface distance, wall
 *        thickness and curvature along the probe z, coupling) and the FMC frame synthesised from it.
 *
 * Probe frame: origin at the centre of the contact face (the wedge's bottom), z into the part, x along the element
 * row, so the imaging plane of snake_ut (x along the row, z into the part, surface at z = 0 under the array centre)
 * is the probe's x-z plane once the contact face sits on the surface.
 * - The front surface is where the probe z axis meets the specimen's scanning face (plate: z = 0 inside the
 *   plate's outline; pipe: the outer cylinder). gap = distance from the contact face to it along z (> 0: lifted).
 * - Coupled while gap <= compliance (the compliant end effector closes the gap) and the tilt between the probe z and
 *   the inward surface normal is <= max_tilt; otherwise coupling_loss: no energy enters the part.
 * - Defects: each one's point nearest to the imaging plane (SDH: on its axis segment; notch: on its length segment;
 *   FBH: its bottom, less its radius), at depth z - gap below the surface; its amplitude is multiplied by the two-way
 *   elevation beam factor 0.25^((2 d / w)^2) (d its distance from the plane, w the one-way -6 dB beam width), and it
 *   is left out below min_elevation_factor or outside the wall.
 * - Wall thickness along the probe z: thickness / cos(tilt). Pipe: the surface in the imaging plane is an arc of
 *   radius R / (1 - (x_probe . axis)^2); the back wall stays planar in the 2-D model. The weld cap is not modelled.
 */
#pragma once

#include <snake_sim/instrument/instrument_options.h>
#include <snake_ut/fmc.h>
#include <snake_ut/forward_model.h>
#include <snake_ut/instrument_protocol.h>
#include <snake_ut/models.h>
#include <snake_world/scene.h>

#include <string>
#include <vector>

namespace snake_sim {
namespace instrument {

/** @brief What the probe sees from its pose. */
struct ProbeView {
  bool coupled = false;         ///< energy enters the part
  std::string reason;           ///< why not coupled (empty when coupled)
  bool on_specimen = false;     ///< the probe z axis meets the scanning face
  double gap = 0.0;             ///< m, contact face to the surface along the probe z (> 0: lifted; < 0: pressed in)
  double pushed = 0.0;          ///< m pressed in past the end effector's compliance (> 0: bottomed out, the arm
                                ///< itself pushes on the part; still coupled, a fault for the tests to count)
  double tilt = 0.0;            ///< rad, probe z against the inward surface normal
  double thickness = 0.0;       ///< m, wall along the probe z
  double surface_radius = 0.0;  ///< m, radius of the surface in the imaging plane (0: planar)
  std::vector<snake_ut::Defect> defects;  ///< in the imaging plane, elevation factor folded into amplitude
  std::vector<std::string> defect_ids;    ///< scene ids, one per entry of defects
};

/**
 * @brief The view of @p probe from @p probe_in_specimen (probe frame in the specimen frame).
 * @param specimen the scene's specimen @param probe the array (elevation) @param options geometry options
 */
ProbeView viewFromProbe(const snake_world::Specimen& specimen, const snake_world::Pose& probe_in_specimen,
                        const snake_ut::LinearArray& probe, const GeometryOptions& options);

/** @brief Synthesises FMC frames from the probe pose with snake_ut's FmcSimulator. */
class FrameSynthesizer {
 public:
  /**
   * @param specimen the scene's specimen (material, shape, defects)
   * @param setup probe, couplant and wave mode (e.g. from config/tfm.yaml + config/probe_5l64.yaml); its specimen
   *        and surface are replaced from the scene at each frame
   * @param model forward-model options (noise, walls, seed); sampling, samples, start time, gain and bits come from
   *        each acquisition configuration
   * @param geometry coupling and projection options
   * @throws snake_common::OptionsError when an option is invalid (snake_ut::ConfigError is one)
   */
  FrameSynthesizer(const snake_world::Specimen& specimen, const snake_ut::AcousticSetup& setup,
                   const snake_ut::ForwardModelOptions& model, const GeometryOptions& geometry);

  /**
   * @brief One int16 FMC frame for @p config seen from @p probe_in_specimen.
   * @param frame noise realisation index @param view receives the view used (optional)
   * @throws snake_ut::DataError when config.elements exceeds the probe's elements
   */
  snake_ut::FmcData synthesize(const snake_world::Pose& probe_in_specimen, const snake_ut::AcquisitionConfig& config,
                               std::uint32_t frame, ProbeView* view = nullptr) const;

  /** @brief The probe in use. */
  const snake_ut::LinearArray& probe() const { return setup_.probe; }

 private:
  snake_world::Specimen specimen_;
  snake_ut::AcousticSetup setup_;
  snake_ut::ForwardModelOptions model_;
  GeometryOptions geometry_;
};

}  // namespace instrument
}  // namespace snake_sim
