#pragma once
// `track`: the paper's course (§VIII, Fig. 12, Table IV) walked by each listed ROM under the
// path follower; completion time per course row, falls and off-track runs (docs/evaluation_track.md).
#include <nlohmann/json.hpp>
#include <string>

#include "romopt/study/study.h"
#include "romopt/terrain/terrain.h"

namespace romopt::study {

StudySpec track_study();

/// The course's path (for the path follower: the segments without their "slope" and "row") and
/// its ground: one tile per straight, arcs cut into tiles of at most `arc_tile` rad, each tile
/// `width` m wide around the path, a straight's tile inclined by its "slope" (rise over run along
/// the path; −0.2: 20 % downhill), each segment starting at the height where the previous one
/// ended; a flat pad of `pad` m before the start and after the end. InputError naming `where`.
struct Course {
  nlohmann::json path;       ///< Path::from_json form
  terrain::Terrain terrain;
  nlohmann::json rows;       ///< [{"name": row, "segments": [indices]}], in course order
};
Course build_course(const nlohmann::json& course, const std::string& where);

}  // namespace romopt::study
