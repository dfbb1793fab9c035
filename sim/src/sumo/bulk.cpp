// trafficloop's bulk reader for the SUMO backend: one C call per step that
// advances SUMO and reads back everything the Rust side needs (every
// vehicle and walking person, departures, arrivals, teleports, signal
// states, collisions) straight from libsumo's C++ API.
//
// It links against the `_libsumo.so` that the embedded Python imported, so
// it drives that same simulation (Python starts it, adds and commands the
// ego, closes it). Going through C++ instead of libsumo's Python wrappers
// removes the cost of building Python objects per vehicle and variable
// (~0.8 us per variable and vehicle-step, against SUMO's own ~4 us per
// vehicle-step). Compiled on first use and cached (`sim/src/sumo/bulk.rs`).
//
// Vehicles and persons get small integer handles at departure; their SUMO
// ids, sizes and class are reported once (the `new_*` lists), after which
// rows hold numbers only. Every buffer stays valid until the next call.

#include <libsumo/libsumo.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <unordered_map>
#include <vector>

namespace {

struct Row {
    uint32_t handle;
    double x, y, angle, speed;
    int64_t lane;
};

struct NewAgent {
    uint32_t handle;
    double length, width;
    const char* id;
    const char* vclass;
};

struct Signal {
    const char* id;
    const char* state;
};

struct Collision {
    uint8_t collider_is_person;
    uint32_t collider;
    uint8_t victim_is_person;
    uint32_t victim;
};

// Agents that departed this step: the rows Rust reads and the strings
// their pointers refer to.
struct Departures {
    std::vector<std::string> ids, vclasses;
    std::vector<NewAgent> agents;

    void clear() {
        ids.clear();
        vclasses.clear();
        agents.clear();
    }
    void add(uint32_t handle, const std::string& id, std::string vclass, double length, double width) {
        ids.push_back(id);
        vclasses.push_back(std::move(vclass));
        agents.push_back({handle, length, width, nullptr, nullptr});
    }
    // Pointers are taken once the string vectors have stopped growing.
    void finish() {
        for (size_t i = 0; i < agents.size(); i++) {
            agents[i].id = ids[i].c_str();
            agents[i].vclass = vclasses[i].c_str();
        }
    }
};

struct State {
    std::unordered_map<std::string, uint32_t> vehicles, persons;
    std::unordered_map<std::string, int64_t> lanes;
    std::vector<std::string> lights;
    uint32_t next_vehicle = 0, next_person = 0;
    // Outputs of the last step.
    std::vector<Row> vehicle_rows, person_rows;
    Departures new_vehicles, new_persons;
    std::vector<uint32_t> arrived_vehicles, arrived_persons, teleport_start, teleport_end;
    std::vector<std::string> light_states;
    std::vector<Signal> signals;
    std::vector<Collision> collisions;
    std::string error;
};

State state;

int64_t lane_index(const std::string& lane) {
    auto it = state.lanes.find(lane);
    return it == state.lanes.end() ? -1 : it->second;
}

void handles_of(const std::vector<std::string>& ids, const std::unordered_map<std::string, uint32_t>& map,
                std::vector<uint32_t>& out) {
    out.clear();
    for (const auto& id : ids) {
        auto it = map.find(id);
        if (it != map.end()) out.push_back(it->second);
    }
}

// (is person, handle) of a vehicle or person id; false if it is neither.
bool agent_ref(const std::string& id, uint8_t& is_person, uint32_t& handle) {
    auto v = state.vehicles.find(id);
    if (v != state.vehicles.end()) {
        is_person = 0;
        handle = v->second;
        return true;
    }
    auto p = state.persons.find(id);
    if (p != state.persons.end()) {
        is_person = 1;
        handle = p->second;
        return true;
    }
    return false;
}

void step() {
    using namespace libsumo;
    Simulation::step();
    State& s = state;

    s.new_vehicles.clear();
    for (const auto& id : Simulation::getDepartedIDList()) {
        uint32_t h = s.next_vehicle++;
        s.vehicles[id] = h;
        s.new_vehicles.add(h, id, Vehicle::getVehicleClass(id), Vehicle::getLength(id), Vehicle::getWidth(id));
    }
    s.new_vehicles.finish();
    s.new_persons.clear();
    for (const auto& id : Simulation::getDepartedPersonIDList()) {
        uint32_t h = s.next_person++;
        s.persons[id] = h;
        s.new_persons.add(h, id, std::string(), Person::getLength(id), Person::getWidth(id));
    }
    s.new_persons.finish();

    // Vehicle::getIDList lists what is on the network (not teleporting).
    s.vehicle_rows.clear();
    for (const auto& id : Vehicle::getIDList()) {
        auto it = s.vehicles.find(id);
        if (it == s.vehicles.end()) continue;
        const TraCIPosition p = Vehicle::getPosition(id);
        s.vehicle_rows.push_back(
            {it->second, p.x, p.y, Vehicle::getAngle(id), Vehicle::getSpeed(id), lane_index(Vehicle::getLaneID(id))});
    }
    // Persons riding a vehicle are not agents of their own.
    s.person_rows.clear();
    for (const auto& id : Person::getIDList()) {
        auto it = s.persons.find(id);
        if (it == s.persons.end() || !Person::getVehicle(id).empty()) continue;
        const TraCIPosition p = Person::getPosition(id);
        s.person_rows.push_back(
            {it->second, p.x, p.y, Person::getAngle(id), Person::getSpeed(id), lane_index(Person::getLaneID(id))});
    }

    s.light_states.clear();
    for (const auto& tl : s.lights) s.light_states.push_back(TrafficLight::getRedYellowGreenState(tl));
    s.signals.clear();
    for (size_t i = 0; i < s.lights.size(); i++) s.signals.push_back({s.lights[i].c_str(), s.light_states[i].c_str()});

    s.collisions.clear();
    for (const auto& c : Simulation::getCollisions()) {
        Collision row{};
        if (agent_ref(c.collider, row.collider_is_person, row.collider) &&
            agent_ref(c.victim, row.victim_is_person, row.victim))
            s.collisions.push_back(row);
    }
    handles_of(Simulation::getStartingTeleportIDList(), s.vehicles, s.teleport_start);
    handles_of(Simulation::getEndingTeleportIDList(), s.vehicles, s.teleport_end);
    const std::vector<std::string> arrived = Simulation::getArrivedIDList();
    handles_of(arrived, s.vehicles, s.arrived_vehicles);
    for (const auto& id : arrived) s.vehicles.erase(id);
    const std::vector<std::string> arrived_persons = Simulation::getArrivedPersonIDList();
    handles_of(arrived_persons, s.persons, s.arrived_persons);
    for (const auto& id : arrived_persons) s.persons.erase(id);
}

// Runs `f`, turning a C++ exception into 1 and its message into the
// reader's error; 0 on success.
template <typename F>
int guarded(F f) {
    try {
        f();
        return 0;
    } catch (const std::exception& e) {
        state.error = e.what();
    } catch (...) {
        state.error = "unknown C++ exception";
    }
    return 1;
}

}  // namespace

extern "C" {

/// What one step read; every pointer stays valid until the next call.
struct TlStep {
    const Row* vehicles;
    size_t n_vehicles;
    const Row* persons;
    size_t n_persons;
    const NewAgent* new_vehicles;
    size_t n_new_vehicles;
    const NewAgent* new_persons;
    size_t n_new_persons;
    const uint32_t* arrived_vehicles;
    size_t n_arrived_vehicles;
    const uint32_t* arrived_persons;
    size_t n_arrived_persons;
    const uint32_t* teleport_start;
    size_t n_teleport_start;
    const uint32_t* teleport_end;
    size_t n_teleport_end;
    const Signal* signals;
    size_t n_signals;
    const Collision* collisions;
    size_t n_collisions;
};

/// Layout version of this interface; the Rust side checks it.
uint32_t tl_bulk_abi() { return 2; }

/// The message of the last failed call.
const char* tl_bulk_error() { return state.error.c_str(); }

/// Forgets the previous run and takes our lane order (lane id -> index)
/// and the traffic lights of the simulation Python has just started.
int tl_bulk_reset(const char* const* lanes, size_t n_lanes) {
    return guarded([&] {
        state = State();
        for (size_t i = 0; i < n_lanes; i++) state.lanes.emplace(lanes[i], static_cast<int64_t>(i));
        state.lights = libsumo::TrafficLight::getIDList();
    });
}

/// Advances SUMO by one step and reads nothing: libsumo's own cost, for
/// the overhead benchmark. The bookkeeping misses what happened in such a
/// step, so a run advanced this way is not read again until a reset.
int tl_bulk_advance() {
    return guarded([] { libsumo::Simulation::step(); });
}

/// Advances SUMO by one step and fills `out`; 0 on success.
int tl_bulk_step(TlStep* out) {
    return guarded([out] {
        step();
        const State& s = state;
        *out = TlStep{s.vehicle_rows.data(),          s.vehicle_rows.size(),         s.person_rows.data(),
                      s.person_rows.size(),           s.new_vehicles.agents.data(),  s.new_vehicles.agents.size(),
                      s.new_persons.agents.data(),    s.new_persons.agents.size(),   s.arrived_vehicles.data(),
                      s.arrived_vehicles.size(),      s.arrived_persons.data(),      s.arrived_persons.size(),
                      s.teleport_start.data(),        s.teleport_start.size(),       s.teleport_end.data(),
                      s.teleport_end.size(),          s.signals.data(),              s.signals.size(),
                      s.collisions.data(),            s.collisions.size()};
    });
}
}
