# The Python side of trafficloop's SUMO backend: start, ego commands and
# close through libsumo's Python API. Each step is advanced and read back by
# the C++ reader (bulk.cpp), which links against this same libsumo module
# and so drives the simulation started here.
import libsumo as ls


def start(args):
    ls.start(args)


def set_vtypes(tau, min_gap, accel, decel, speed_factor, speed_dev, lc_cooperative):
    # Every vehicle type but pedestrians': those of the network and route
    # files and SUMO's defaults, before any vehicle departs.
    for t in ls.vehicletype.getIDList():
        if ls.vehicletype.getVehicleClass(t) == "pedestrian":
            continue
        ls.vehicletype.setTau(t, tau)
        ls.vehicletype.setMinGap(t, min_gap)
        ls.vehicletype.setAccel(t, accel)
        ls.vehicletype.setDecel(t, decel)
        ls.vehicletype.setSpeedFactor(t, speed_factor)
        ls.vehicletype.setSpeedDeviation(t, speed_dev)
        ls.vehicletype.setParameter(t, "laneChangeModel.lcCooperative", str(lc_cooperative))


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
