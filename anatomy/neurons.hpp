// The naming rules of C. elegans neurons, in one place: which class a neuron
// belongs to (AVB for AVBL and AVBR, DB for DB01..DB07).
#pragma once

#include <string>
#include <string_view>

namespace lockworm::anatomy {

// The class of a neuron name: the name without its side letters (L/R
// bilateral, D/V radial) or its number along the ventral cord, as the report
// groups traces: AVAL -> AVA, RMDDL -> RMD, DB07 -> DB, I1L -> I1, DB_u3 -> DB.
std::string neuron_class(std::string_view name);

// Whether `name` is in the class or subclass `cls` as a scene names it for
// ablation or overrides: `cls` followed only by side letters (L, R, D, V),
// digits or a motor-circuit unit tag (_u<k>). RMDD selects RMDDL and RMDDR.
bool in_class(const std::string& name, const std::string& cls);

}  // namespace lockworm::anatomy
