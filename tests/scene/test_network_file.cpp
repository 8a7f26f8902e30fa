// lockworm network files (scene/network_file.hpp): a shipped circuit written
// and read back is the same circuit, field by field; every malformed file is
// refused with the file, the key path and what is allowed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "neural/circuits.hpp"
#include "scene/network_file.hpp"
#include "scene/neuroml.hpp"
#include "scene/reader.hpp"

namespace lockworm::scene {
namespace {

std::string written(const neural::Circuit& c) {
  std::ostringstream out;
  write_network(c, "a test", out);
  return out.str();
}

TEST(NetworkFile, TheMotorCircuitComesBackFieldByField) {
  neural::Circuit a = neural::motor_circuit();
  // One receptor with a gain of its own, which the file must carry too.
  a.proprioceptors.front().gain_mV = 140.0;
  const neural::Circuit b = parse_network(written(a), "motor.json");
  EXPECT_EQ(b.name, a.name);
  const neural::Network &x = a.network, &y = b.network;
  ASSERT_EQ(y.neurons.size(), x.neurons.size());
  for (std::size_t i = 0; i < x.neurons.size(); ++i) {
    const neural::Neuron &p = x.neurons[i], &q = y.neurons[i];
    EXPECT_EQ(q.name, p.name);
    EXPECT_EQ(q.model, p.model) << p.name;
    EXPECT_EQ(q.capacitance_pF, p.capacitance_pF) << p.name;
    EXPECT_EQ(q.leak_nS, p.leak_nS) << p.name;
    EXPECT_EQ(q.rest_mV, p.rest_mV) << p.name;
    EXPECT_EQ(q.on_mV, p.on_mV) << p.name;
    EXPECT_EQ(q.off_mV, p.off_mV) << p.name;
    EXPECT_EQ(q.initially_on, p.initially_on) << p.name;
    EXPECT_EQ(std::isnan(q.initial_mV), std::isnan(p.initial_mV)) << p.name;
  }
  ASSERT_EQ(y.chemical.size(), x.chemical.size());
  for (std::size_t i = 0; i < x.chemical.size(); ++i) {
    EXPECT_EQ(y.chemical[i].pre, x.chemical[i].pre);
    EXPECT_EQ(y.chemical[i].post, x.chemical[i].post);
    EXPECT_EQ(y.chemical[i].cls, x.chemical[i].cls);
    EXPECT_EQ(y.chemical[i].conductance_nS, x.chemical[i].conductance_nS);  // exact: full precision in the file
  }
  ASSERT_EQ(y.gap.size(), x.gap.size());
  for (std::size_t i = 0; i < x.gap.size(); ++i) {
    EXPECT_EQ(y.gap[i].a, x.gap[i].a);
    EXPECT_EQ(y.gap[i].b, x.gap[i].b);
    EXPECT_EQ(y.gap[i].conductance_nS, x.gap[i].conductance_nS);
  }
  ASSERT_EQ(y.muscle.size(), x.muscle.size());
  for (std::size_t i = 0; i < x.muscle.size(); ++i) {
    EXPECT_EQ(y.muscle[i].neuron, x.muscle[i].neuron);
    EXPECT_EQ(y.muscle[i].muscle, x.muscle[i].muscle);
    EXPECT_EQ(y.muscle[i].weight, x.muscle[i].weight);
  }
  EXPECT_EQ(y.muscle_count, x.muscle_count);
  EXPECT_EQ(y.excitatory_reversal_mV, x.excitatory_reversal_mV);
  EXPECT_EQ(y.inhibitory_reversal_mV, x.inhibitory_reversal_mV);
  EXPECT_EQ(y.sigmoid_half_mV, x.sigmoid_half_mV);
  EXPECT_EQ(y.sigmoid_slope_mV, x.sigmoid_slope_mV);
  EXPECT_EQ(y.muscle_tau_s, x.muscle_tau_s);
  EXPECT_EQ(y.theta_max, x.theta_max);
  ASSERT_EQ(b.proprioceptors.size(), a.proprioceptors.size());
  // The file lists roles with their neurons, so they come back in neuron order.
  for (const neural::Proprioceptor& p : a.proprioceptors) {
    bool found = false;
    for (const neural::Proprioceptor& q : b.proprioceptors)
      found |= q.neuron == p.neuron && q.ventral == p.ventral && q.from == p.from && q.to == p.to &&
               q.gain_mV == p.gain_mV;
    EXPECT_TRUE(found) << x.neurons[static_cast<std::size_t>(p.neuron)].name;
  }
  ASSERT_EQ(b.sensors.size(), a.sensors.size());
  for (const neural::SensoryNeuron& s : a.sensors) {
    bool found = false;
    for (const neural::SensoryNeuron& t : b.sensors) found |= t.neuron == s.neuron && t.sense == s.sense;
    EXPECT_TRUE(found) << x.neurons[static_cast<std::size_t>(s.neuron)].name;
  }
  EXPECT_EQ(b.forward_command, a.forward_command);
  EXPECT_EQ(b.backward_command, a.backward_command);
  EXPECT_EQ(written(b), written(a)) << "writing what was read gives the same file";
}

// The message a document gets from `read`, or "" when it is accepted.
template <typename Read>
std::string refused_by(Read read, const std::string& document) {
  try {
    read(document);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
std::string refusal(const std::string& document) {
  return refused_by([](const std::string& d) { parse_network(d, "net.json"); }, document);
}

const std::string kHead = R"({"lockworm_network": 1, "name": "n", )";

TEST(NetworkFile, BadFilesNameTheKeyAndWhatIsAllowed) {
  const struct {
    std::string document, message;
  } cases[] = {
      {"{", "net.json: not valid JSON"},
      {R"({"name": "n"})", "net.json: lockworm_network: 0 is not a version this program reads; allowed: 1"},
      {R"({"lockworm_network": 2, "name": "n"})", "lockworm_network: 2 is not a version"},
      {R"({"lockworm_network": 1})", "net.json: name: missing"},
      {kHead + R"("neuronz": []})", "net.json: neuronz: unknown key"},
      {kHead + R"("neurons": [{"name": "A", "model": "spiking"}]})",
       "net.json: neurons[0].model: 'spiking' is not allowed; allowed: graded, bistable"},
      {kHead + R"("neurons": [{"name": "A"}, {"name": "A"}]})",
       "net.json: neurons[1].name: 'A' names an earlier neuron too"},
      {kHead + R"("neurons": [{"name": "A", "model": "bistable", "on_mV": -30, "off_mV": -20}]})",
       "neurons[0].off_mV: must be below on_mV"},
      {kHead + R"("neurons": [{"name": "A", "sense": "smell"}]})", "neurons[0].sense: 'smell' is not allowed; allowed: gentle_touch_anterior"},
      {kHead + R"("neurons": [{"name": "A", "command": "sideways"}]})", "neurons[0].command: 'sideways' is not allowed"},
      {kHead + R"("neurons": [{"name": "A", "proprioceptor": {"side": "dorsal", "from": 0.5, "to": 0.2}}]})",
       "neurons[0].proprioceptor.to: must be beyond from"},
      {kHead + R"("neurons": [{"name": "A", "proprioceptor": {"side": "dorsal", "from": 0, "to": 1, "gain_mV": 1e6}}]})",
       "neurons[0].proprioceptor.gain_mV: 1e+06 is out of range; allowed: -1e5..1e5 mV per unit strain"},
      {kHead + R"("neurons": [{"name": "A", "capacitance_pF": 0}]})", "neurons[0].capacitance_pF: 0 is out of range"},
      {kHead + R"("neurons": [{"name": "A"}], "chemical": [{"pre": "A", "post": "B", "class": "excitatory", "nS": 1}]})",
       "net.json: chemical[0].post: 'B' is not a neuron of this network"},
      {kHead + R"("neurons": [{"name": "A"}], "chemical": [{"pre": "A", "post": "A", "class": "modulatory", "nS": 1}]})",
       "chemical[0].class: 'modulatory' is not allowed; allowed: excitatory, inhibitory"},
      {kHead + R"("neurons": [{"name": "A"}], "gap": [{"a": "A", "b": "A", "nS": 1}]})",
       "gap[0].b: joins a neuron to itself"},
      {kHead + R"("neurons": [{"name": "A"}, {"name": "B"}], "gap": [{"a": "A", "b": "B", "nS": -1}]})",
       "gap[0].nS: -1 is out of range; allowed: 0..1e4 nS"},
      {kHead + R"("neurons": [{"name": "A"}], "muscle": [{"neuron": "A", "muscle": "MVL24", "weight": 1}]})",
       "muscle[0].muscle: 'MVL24' is not a body-wall muscle"},
      {kHead + R"("engine": {"sigmoid_slope_mV": 0}})", "net.json: engine.sigmoid_slope_mV: 0 is out of range"},
  };
  for (const auto& c : cases) {
    const std::string got = refusal(c.document);
    EXPECT_NE(got.find(c.message), std::string::npos) << "document: " << c.document << "\nmessage: " << got;
  }
  EXPECT_EQ(refusal(kHead + R"("neurons": [{"name": "A"}]})"), "") << "every other key has a default";
}

// NeuroML2 import (scene/neuroml.hpp) of a small file in c302's shape,
// tests/scene/neuroml/two-cells.nml: every number comes from its attributes
// by the documented mapping.
TEST(NeuromlImport, MapsCellsSynapsesJunctionsAndMusclesByTheDocumentedRule) {
  const NeuromlImport im = import_neuroml(LOCKWORM_TEST_DATA "/neuroml/two-cells.nml");
  const neural::Network& net = im.circuit.network;
  EXPECT_EQ(im.circuit.name, "two_cells_net");
  ASSERT_EQ(net.neurons.size(), 2u) << "MDL07 is a muscle, not a neuron";
  const neural::Neuron& avb = net.neurons[static_cast<std::size_t>(net.find("AVBL"))];
  EXPECT_DOUBLE_EQ(avb.capacitance_pF, 2.0);  // C="2 pF"
  EXPECT_DOUBLE_EQ(avb.leak_nS, 0.2);         // leakConductance="0.2 nS"
  EXPECT_DOUBLE_EQ(avb.rest_mV, -40.0);       // leakReversal="-40mV"
  const neural::Neuron& db = net.neurons[static_cast<std::size_t>(net.find("DB1"))];
  EXPECT_EQ(db.capacitance_pF, neural::Neuron{}.capacitance_pF) << "GenericNeuronCell has no mapping: the default neuron";
  ASSERT_EQ(net.chemical.size(), 3u);
  EXPECT_DOUBLE_EQ(net.chemical[0].conductance_nS, 0.05 * 3);  // graded 0.05nS x weight 3
  EXPECT_EQ(net.chemical[0].cls, neural::SynapseClass::excitatory);
  EXPECT_DOUBLE_EQ(net.chemical[1].conductance_nS, 0.030 * 2);  // 30pS x 2
  EXPECT_EQ(net.chemical[1].cls, neural::SynapseClass::inhibitory) << "erev -70mV";
  EXPECT_DOUBLE_EQ(net.chemical[2].conductance_nS, 0.1 * 1.5);  // event synapse: gbase x weight
  ASSERT_EQ(net.gap.size(), 1u);
  EXPECT_DOUBLE_EQ(net.gap[0].conductance_nS, 0.020 * 2);
  ASSERT_EQ(net.muscle.size(), 1u);
  EXPECT_DOUBLE_EQ(net.muscle[0].weight, 6.0 / 12.0) << "weight x the connectome's 1/12 per synapse";
  EXPECT_DOUBLE_EQ(net.sigmoid_half_mV, -30.0);  // Vth
  EXPECT_DOUBLE_EQ(net.sigmoid_slope_mV, 4.0);   // delta
  EXPECT_DOUBLE_EQ(net.inhibitory_reversal_mV, -70.0);
  EXPECT_EQ(im.circuit.forward_command, std::vector<int>{net.find("AVBL")}) << "the role from the name";
  std::string report;
  for (const std::string& line : im.unmapped) report += line + "\n";
  for (const char* named : {"GenericNeuronCell", "fast", "leaky", "proprioception"})
    EXPECT_NE(report.find(named), std::string::npos) << named << " is not reported:\n" << report;
  // The import is a circuit like any other: the network file holds it.
  EXPECT_EQ(written(parse_network(written(im.circuit), "again.json")), written(im.circuit));
}

std::string neuroml_refusal(const std::string& document) {
  return refused_by([](const std::string& d) { import_neuroml_text(d, "net.nml"); }, document);
}

TEST(NeuromlImport, BadDocumentsNameTheElementAndWhatIsAllowed) {
  const std::string pop = R"(<population id="A" component="c"><instance id="0"/></population>)";
  const struct {
    std::string document, message;
  } cases[] = {
      {"<neuroml", "net.nml: not valid XML"},
      {"<lems/>", "net.nml: no <neuroml> root element"},
      {"<neuroml><network id='a'/><network id='b'/></neuroml>", "2 <network> elements; allowed: exactly one"},
      {"<neuroml><gapJunction id='g' conductance='5 furlongs'/><network id='n'/></neuroml>",
       "<gapJunction id=\"g\">: conductance=\"5 furlongs\" is not a number with a unit; allowed units:"},
      {"<neuroml><network id='n'>" + pop +
           "<electricalProjection id='p'><electricalConnection id='0' preCell='../A/0' postCell='../B/0' synapse='g'/>"
           "</electricalProjection></network></neuroml>",
       "<electricalConnection id=\"0\">: synapse 'g' is not defined"},
      {"<neuroml><gapJunction id='g' conductance='5pS'/><network id='n'>" + pop +
           "<electricalProjection id='p'><electricalConnection id='0' preCell='../A/0' postCell='../B/0' synapse='g'/>"
           "</electricalProjection></network></neuroml>",
       "refers to cell 0 of population 'B', which the network does not have"},
      {"<neuroml><gradedSynapse id='s' conductance='5pS' erev='0mV' Vth='-30mV' delta='4mV'/><network id='n'>" + pop +
           "<population id='MDL07' component='m'><instance id='0'/></population>"
           "<continuousProjection id='p'><continuousConnectionInstanceW id='0' preCell='../A/0' postCell='../MDL07/0'"
           " preComponent='s' postComponent='s' weight='-2'/></continuousProjection></network></neuroml>",
       "<continuousConnectionInstanceW id=\"0\">: a negative weight; allowed: >= 0 (the sign comes from the synapse's erev)"},
  };
  for (const auto& c : cases) {
    const std::string got = neuroml_refusal(c.document);
    EXPECT_NE(got.find(c.message), std::string::npos) << "document: " << c.document << "\nmessage: " << got;
  }
}

// c302's gradedSynapse2 (its parameter set C2, after Kunert et al. 2017):
// the engine transmits its steady state. The reference is the synapse's own
// kinetics, ds/dt = ar phi (1 - s) - ad s, integrated to rest at several
// presynaptic potentials: g s must equal what the engine's graded synapse
// of the mapped conductance, half and slope gives there.
TEST(NeuromlImport, C302GradedSynapse2IsItsSteadyState) {
  const auto document = [](const std::string& beta) {
    return R"(<neuroml id="k">
    <silentSynapse id="silent"/>
    <gradedSynapse2 id="exc" conductance="20 nS" ar="0.08 per_s" ad="18 per_s" beta=")" + beta +
           R"(" vth="-10 mV" erev="10 mV"/>
    <network id="n">
      <population id="DB1" component="GenericNeuronCell"><instance id="0"/></population>
      <population id="DB2" component="GenericNeuronCell"><instance id="0"/></population>
      <continuousProjection id="p"><continuousConnectionInstanceW id="0" preCell="../DB1/0/GenericNeuronCell"
        postCell="../DB2/0/GenericNeuronCell" preComponent="silent" postComponent="exc" weight="2"/></continuousProjection>
    </network></neuroml>)";
  };
  const NeuromlImport im = import_neuroml_text(document("0.21 per_mV"), "c2.nml");
  const neural::Network& net = im.circuit.network;
  ASSERT_EQ(net.chemical.size(), 1u);
  EXPECT_EQ(net.chemical[0].cls, neural::SynapseClass::excitatory);
  EXPECT_DOUBLE_EQ(net.excitatory_reversal_mV, 10.0);
  const double ar = 0.08, ad = 18.0, beta = 0.21, vth = -10.0, g = 20.0 * 2;
  for (const double v_pre : {-60.0, -20.0, -10.0, -5.0, 10.0, 40.0}) {
    const double phi = 1.0 / (1.0 + std::exp(beta * (vth - v_pre)));
    double s = 0.0;
    const double dt = 1e-4;  // s; the slowest rate is ad = 18 /s
    for (int k = 0; k < 20000; ++k) s += dt * (ar * phi * (1.0 - s) - ad * s);
    const double engine = net.chemical[0].conductance_nS /
                          (1.0 + std::exp(-(v_pre - net.sigmoid_half_mV) / net.sigmoid_slope_mV));
    EXPECT_NEAR(engine, g * s, 1e-9 * g) << "at V_pre = " << v_pre << " mV";
  }
  std::string report;
  for (const std::string& line : im.unmapped) report += line + "\n";
  EXPECT_NE(report.find("gradedSynapse2 time course"), std::string::npos) << report;
  EXPECT_NE(neuroml_refusal(document("0 per_mV")).find("<gradedSynapse2 id=\"exc\">: ar, ad and beta must be > 0"),
            std::string::npos);
  EXPECT_NE(neuroml_refusal(document("0.2 per_furlong")).find("allowed units: per_V, per_mV"), std::string::npos);
}

// c302's conductance-based levels (C, C1, C2) define their cells as
// <cell>s: the engine keeps the passive membrane.
// tests/scene/neuroml/conductance-cell.nml; its surface by hand: a soma
// sphere of diameter 5 um (pi d^2) and a dendrite that starts at the soma's
// distal point (diameter 5) and tapers to 1 um over 10 um (a frustum's side,
// pi (r1 + r2) sqrt((r1 - r2)^2 + L^2)).
TEST(NeuromlImport, ConductanceBasedCellKeepsItsPassiveMembrane) {
  const NeuromlImport im = import_neuroml(LOCKWORM_TEST_DATA "/neuroml/conductance-cell.nml");
  ASSERT_EQ(im.circuit.network.neurons.size(), 1u);
  const neural::Neuron& n = im.circuit.network.neurons[0];
  const double area_um2 = std::numbers::pi * 5.0 * 5.0 + std::numbers::pi * (2.5 + 0.5) * std::sqrt(2.0 * 2.0 + 10.0 * 10.0);
  // 1 uF/cm2 = 0.01 pF/um2; 0.005 mS/cm2 = 5e-5 nS/um2.
  EXPECT_NEAR(n.capacitance_pF, 0.01 * area_um2, 1e-12);
  EXPECT_NEAR(n.leak_nS, 5e-5 * area_um2, 1e-15);
  EXPECT_DOUBLE_EQ(n.rest_mV, -50.0) << "the passive channel's erev";
  EXPECT_DOUBLE_EQ(n.initial_mV, -45.0);
  std::string report;
  for (const std::string& line : im.unmapped) report += line + "\n";
  EXPECT_NE(report.find("Generic:k_slow"), std::string::npos) << "the active channel is reported:\n" << report;
  EXPECT_EQ(report.find("cell types without a mapping"), std::string::npos) << report;
  EXPECT_NE(neuroml_refusal(R"(<neuroml><cell id="x"><morphology id="m"/></cell><network id="n"/></neuroml>)")
                .find("<cell id=\"x\">: no membrane area"),
            std::string::npos);
}

}  // namespace
}  // namespace lockworm::scene
