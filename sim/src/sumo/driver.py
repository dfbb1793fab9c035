# The libsumo side of trafficloop's SUMO backend: one call per step that
# advances SUMO and returns everything the Rust side needs (subscription
# results of every vehicle and person, teleports, signal states,
# collisions), so state is read in one bulk call, not per-vehicle getters.
import libsumo as ls

# Per step (traci.constants): POSITION 0x42, ANGLE 0x43, SPEED 0x40,
# LANE_ID 0x51; persons also VEHICLE 0xc3 (set while riding). Acceleration
# is derived from the speeds in Rust (each subscribed variable costs libsumo
# ~0.8 us per vehicle-step, ~20% of SUMO's own step time). Length, width and
# class do not change during a trip: they are read once at departure (each
# subscribed variable costs SUMO time every step, and libsumo files a
# person's LENGTH/WIDTH under its type anyway).
VEH_VARS = (0x42, 0x43, 0x40, 0x51)
PER_VARS = (0x42, 0x43, 0x40, 0x51, 0xc3)
# DEPARTED_VEHICLES 0x74, ARRIVED_VEHICLES 0x7a, DEPARTED_PERSONS 0x25,
# ARRIVED_PERSONS 0x27, TELEPORT_STARTING 0x76, TELEPORT_ENDING 0x78.
SIM_VARS = (0x74, 0x7a, 0x25, 0x27, 0x76, 0x78)
TL_STATE = 0x20
# Vehicles and persons get small integer handles at departure; their SUMO
# ids, sizes and class are sent to Rust once, then rows hold numbers only.
_veh = {}
_per = {}
_lane_ix = {}
_next = [0, 0]


def start(args, lane_ids):
    _veh.clear()
    _per.clear()
    _lane_ix.clear()
    _lane_ix.update((s, i) for i, s in enumerate(lane_ids))
    _next[0] = _next[1] = 0
    ls.start(args)
    ls.simulation.subscribe(SIM_VARS)
    for tl in ls.trafficlight.getIDList():
        ls.trafficlight.subscribe(tl, (TL_STATE,))


def step():
    ls.simulationStep()
    s = ls.simulation.getSubscriptionResults()
    vh, ph, li = _veh, _per, _lane_ix
    new_veh = []
    for v in s[0x74]:
        ls.vehicle.subscribe(v, VEH_VARS)
        h = _next[0]
        _next[0] += 1
        vh[v] = h
        new_veh.append((h, v, ls.vehicle.getLength(v), ls.vehicle.getWidth(v), ls.vehicle.getVehicleClass(v)))
    new_per = []
    for p in s[0x25]:
        ls.person.subscribe(p, PER_VARS)
        h = _next[1]
        _next[1] += 1
        ph[p] = h
        new_per.append((h, p, ls.person.getLength(p), ls.person.getWidth(p)))
    veh = []
    for k, r in ls.vehicle.getAllSubscriptionResults().items():
        if len(r) == 4 and k in vh:
            x, y = r[0x42]
            veh.append((vh[k], x, y, r[0x43], r[0x40], li.get(r[0x51], -1)))
    per = []
    for k, r in ls.person.getAllSubscriptionResults().items():
        if len(r) == 5 and k in ph and not r[0xc3]:
            x, y = r[0x42]
            per.append((ph[k], x, y, r[0x43], r[0x40], li.get(r[0x51], -1)))
    tls = [(k, r[TL_STATE]) for k, r in ls.trafficlight.getAllSubscriptionResults().items()]

    def ref(i):
        if i in vh:
            return (False, vh[i])
        if i in ph:
            return (True, ph[i])
        return None

    cols = []
    for c in ls.simulation.getCollisions():
        a, b = ref(c.collider), ref(c.victim)
        if a is not None and b is not None:
            cols.append(a + b)
    tp_start = [vh[v] for v in s[0x76] if v in vh]
    tp_end = [vh[v] for v in s[0x78] if v in vh]
    arr_veh = [vh.pop(v) for v in s[0x7a] if v in vh]
    arr_per = [ph.pop(p) for p in s[0x27] if p in ph]
    return new_veh, veh, new_per, per, arr_veh, arr_per, tp_start, tp_end, tls, cols


def add_ego(vid, edges, depart, depart_pos, depart_lane, max_speed):
    ls.route.add(vid + "_route", edges)
    ls.vehicle.add(vid, vid + "_route", depart=str(depart), departPos=str(depart_pos),
                   departLane=str(depart_lane), departSpeed="0")
    if max_speed > 0:
        ls.vehicle.setMaxSpeed(vid, max_speed)


def command_ego(vid, speed, lane_index, duration):
    # Speed mode 6: only the acceleration/deceleration limits are checked;
    # the planner is responsible for safety. Lane-change mode 257: SUMO's
    # strategic changes (to stay on the route) unless they conflict with
    # ours, our requests executed when they do not collide.
    ls.vehicle.setSpeedMode(vid, 6)
    ls.vehicle.setLaneChangeMode(vid, 257)
    ls.vehicle.setSpeed(vid, speed)
    if lane_index >= 0:
        ls.vehicle.changeLane(vid, lane_index, duration)


def close():
    try:
        ls.close()
    except Exception:
        pass
