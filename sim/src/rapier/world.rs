//! The rapier2d side of the backend: one kinematic position-based rigid body
//! with a cuboid collider per agent, moved by the driver models every step,
//! and rapier's collision pipeline (broad + narrow phase) reporting contacts
//! as collision events. No solver runs: agents are driven, not pushed.

use crate::drivers::drive::Sweep;
use rapier2d::prelude::*;
use std::sync::mpsc::{Receiver, channel};
use trafficloop_core::agent::{AgentId, AgentKind};
use trafficloop_core::geom::P2;

/// Interaction group of pedestrians: people sidestep each other, so
/// pedestrian-pedestrian contacts are not modelled; every other pair is.
const PEDESTRIANS: Group = Group::GROUP_2;
/// Interaction group of everything on wheels.
const WHEELED: Group = Group::GROUP_1;

/// Rapier bodies, colliders and the collision pipeline of one simulation.
pub(super) struct PhysicsWorld {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    pipeline: CollisionPipeline,
    soft_bodies: SoftBodySet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    collector: ChannelEventCollector,
    collisions: Receiver<CollisionEvent>,
    forces: Receiver<ContactForceEvent>,
    tears: Receiver<SoftBodyTearEvent>,
}

impl Clone for PhysicsWorld {
    /// A copy of every body, collider and contact; the event channels are
    /// new (they are drained every step, so nothing is lost) and so is the
    /// pipeline, which holds only scratch space.
    fn clone(&self) -> Self {
        let (cs, collisions) = channel();
        let (fs, forces) = channel();
        let (ts, tears) = channel();
        Self {
            bodies: self.bodies.clone(),
            colliders: self.colliders.clone(),
            islands: self.islands.clone(),
            broad_phase: self.broad_phase.clone(),
            narrow_phase: self.narrow_phase.clone(),
            pipeline: CollisionPipeline::new(),
            soft_bodies: self.soft_bodies.clone(),
            impulse_joints: self.impulse_joints.clone(),
            multibody_joints: self.multibody_joints.clone(),
            collector: ChannelEventCollector::new(cs, fs, ts),
            collisions,
            forces,
            tears,
        }
    }
}

impl PhysicsWorld {
    /// An empty world.
    pub(super) fn new() -> Self {
        let (cs, collisions) = channel();
        let (fs, forces) = channel();
        let (ts, tears) = channel();
        Self {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            pipeline: CollisionPipeline::new(),
            soft_bodies: SoftBodySet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            collector: ChannelEventCollector::new(cs, fs, ts),
            collisions,
            forces,
            tears,
        }
    }

    /// Adds an agent's body (footprint `length` x `width`, centred on `pos`).
    pub(super) fn insert(
        &mut self,
        id: AgentId,
        kind: AgentKind,
        pos: &P2,
        heading: f64,
        length: f64,
        width: f64,
    ) -> RigidBodyHandle {
        let body = RigidBodyBuilder::kinematic_position_based()
            .pose(Pose::new(
                Vector::new(pos.x as f32, pos.y as f32),
                heading as f32,
            ))
            .build();
        let handle = self.bodies.insert(body);
        let groups = if kind == AgentKind::Pedestrian {
            InteractionGroups::new(PEDESTRIANS, WHEELED, InteractionTestMode::And)
        } else {
            InteractionGroups::new(WHEELED, WHEELED | PEDESTRIANS, InteractionTestMode::And)
        };
        let collider = ColliderBuilder::cuboid(length as f32 / 2.0, width as f32 / 2.0)
            .active_collision_types(
                ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_KINEMATIC,
            )
            .active_events(ActiveEvents::COLLISION_EVENTS)
            .collision_groups(groups)
            .user_data(id.0 as u128)
            .build();
        self.colliders
            .insert_with_parent(collider, handle, &mut self.bodies);
        handle
    }

    /// Removes an agent's body and collider.
    pub(super) fn remove(&mut self, handle: RigidBodyHandle) {
        self.bodies.remove(
            handle,
            &mut self.islands,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            true,
        );
    }

    /// Moves a body to its pose for this step.
    pub(super) fn set_pose(&mut self, handle: RigidBodyHandle, pos: &P2, heading: f64) {
        if let Some(b) = self.bodies.get_mut(handle) {
            b.set_position(
                Pose::new(Vector::new(pos.x as f32, pos.y as f32), heading as f32),
                false,
            );
        }
    }

    /// Would moving `me` from its pose (`from`, `from_heading`) to (`to`,
    /// `heading`) make its footprint touch a collider it does not touch now?
    #[allow(clippy::too_many_arguments)]
    pub(super) fn would_touch(
        &self,
        me: RigidBodyHandle,
        from: &P2,
        from_heading: f64,
        to: &P2,
        heading: f64,
        length: f64,
        width: f64,
        pedestrian: bool,
    ) -> bool {
        let mut filter = QueryFilter::default().exclude_rigid_body(me);
        if pedestrian {
            filter = filter.groups(InteractionGroups::new(
                PEDESTRIANS,
                WHEELED,
                InteractionTestMode::And,
            ));
        }
        let qp = self.broad_phase.as_query_pipeline(
            self.narrow_phase.query_dispatcher(),
            &self.bodies,
            &self.colliders,
            filter,
        );
        let shape = Cuboid::new(Vector::new(length as f32 / 2.0, width as f32 / 2.0));
        let pose = |p: &P2, h: f64| Pose::new(Vector::new(p.x as f32, p.y as f32), h as f32);
        // Hits at the new pose are rare; only then look at the current one.
        qp.intersect_shape(pose(to, heading), &shape).any(|(h, _)| {
            !qp.intersect_shape(pose(from, from_heading), &shape)
                .any(|(g, _)| g == h)
        })
    }

    /// Does any agent's collider come within `radius` of `p`?
    pub(super) fn occupied(&self, p: &P2, radius: f64) -> bool {
        let qp = self.broad_phase.as_query_pipeline(
            self.narrow_phase.query_dispatcher(),
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        );
        let ball = Ball::new(radius as f32);
        let pose = Pose::new(Vector::new(p.x as f32, p.y as f32), 0.0);
        qp.intersect_shape(pose, &ball).next().is_some()
    }

    /// Runs collision detection and returns the pairs of agents whose
    /// footprints started touching this step, ordered by id pair.
    pub(super) fn detect(&mut self, out: &mut Vec<(AgentId, AgentId)>) {
        out.clear();
        self.pipeline.step(
            0.0,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &(),
            &self.collector,
        );
        while let Ok(ev) = self.collisions.try_recv() {
            if let CollisionEvent::Started(h1, h2, _) = ev {
                let id =
                    |h: ColliderHandle| self.colliders.get(h).map(|c| AgentId(c.user_data as u32));
                if let (Some(a), Some(b)) = (id(h1), id(h2)) {
                    out.push(if a < b { (a, b) } else { (b, a) });
                }
            }
        }
        while self.forces.try_recv().is_ok() {}
        while self.tears.try_recv().is_ok() {}
        out.sort_unstable();
        out.dedup();
    }
}

impl Sweep for PhysicsWorld {
    /// Sweeps a thin box of half-width `half_width` from `from` along
    /// `heading` for up to `range` metres and returns the first other agent
    /// it meets and the distance to it (rapier shape cast on the colliders
    /// as they were after the last step).
    fn sweep(
        &self,
        me: RigidBodyHandle,
        from: &P2,
        heading: f64,
        half_width: f64,
        range: f64,
    ) -> Option<(AgentId, f64)> {
        let filter = QueryFilter::default().exclude_rigid_body(me);
        let qp = self.broad_phase.as_query_pipeline(
            self.narrow_phase.query_dispatcher(),
            &self.bodies,
            &self.colliders,
            filter,
        );
        let shape = Cuboid::new(Vector::new(0.05, half_width as f32));
        let pose = Pose::new(Vector::new(from.x as f32, from.y as f32), heading as f32);
        let dir = Vector::new(heading.cos() as f32, heading.sin() as f32);
        let options =
            rapier2d::parry::query::ShapeCastOptions::with_max_time_of_impact(range as f32);
        let (h, hit) = qp.cast_shape(&pose, dir, &shape, options)?;
        let id = AgentId(self.colliders.get(h)?.user_data as u32);
        Some((id, hit.time_of_impact as f64))
    }
}
