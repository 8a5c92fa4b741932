#!/usr/bin/env python3
"""Shares of a folded perf profile (inferno-collapse-perf output) by what the work is for.

    perf record -F 2000 --call-graph dwarf,32768 -o perf.data \
        target/release/firetwin run scenarios/class_20a.toml --plant physics --quiet
    perf script -i perf.data | inferno-collapse-perf > perf.folded
    python3 benches/profile/categories.py perf.folded

Each stack goes to the first rule (in the order below) one of whose patterns occurs in it,
looking at the frames from the leaf up; the multibody rules come before the generic joint
and contact rules, so a Jacobian or M^-1 solve done for a contact or joint row counts as
multibody work.
"""
import sys
from collections import OrderedDict

# Work done for one caller, wherever its leaves are: any frame of the stack naming it decides
# first (the look ahead's leaves are trajectory II's path evaluations, which would otherwise
# count as controllers and references).
CALLERS = OrderedDict(
    [
        ("anticipated sideslip (the controllers' look ahead along trajectory II)",
         ["SideslipFeedForward::anticipating"]),
        ("camera (thermal frames, hot spots)", ["ThermalCamera::capture", "ThermalCamera::trace", "ThermalCamera::shade", "detect_flames"]),
        ("fire deposit (spray rays)", ["FireField>::deposit"]),
    ]
)

RULES = OrderedDict(
    [
        ("hooks (track conveyor, friction patches)", ["TrackHooks", "modify_solver_contacts"]),
        ("multibody mass matrix (update_mass_matrix, quadform, LU factor)",
         ["update_mass_matrix", "quadform", "LU<T,R,C>::new", "LU<T,D,D>::new"]),
        ("multibody Jacobians and M^-1 solves for rows (fill_jacobians, LU solve)",
         ["fill_jacobians", "fill_relative_jacobians", "solve_mut", "unit_joint_limit_constraint",
          "unit_joint_motor_constraint"]),
        ("multibody kinematics and integration",
         ["Multibody::forward_kinematics", "update_acceleration", "Multibody::integrate",
          "update_rigid_bodies", "Multibody::"]),
        ("joint constraints (build and solve)", ["joint_constraint", "JointConstraint", "joint_velocity"]),
        ("contacts (narrow phase, contact constraints)",
         ["contact_constraint", "ContactWithCoulombFriction", "narrow_phase", "NarrowPhase",
          "contact_manifold", "ContactManifold", "parry3d::query::contact"]),
        ("broad phase", ["broad_phase", "BroadPhase"]),
        ("rest of the Rapier step (islands, velocities, bookkeeping)", ["rapier3d::"]),
        ("plant outside Rapier (torques, drives, readings)", ["firetwin::sim::"]),
        ("fire field update", ["fire::field", "FireField::step", "firetwin::fire::"]),
        ("controllers and references (arm SMC, chassis SMC, trajectory I / II)",
         ["firetwin::control::", "firetwin::plan::", "firetwin::robot::"]),
        ("mission loop, metrics, logging", ["firetwin::mission", "firetwin::modelsim", "firetwin::report"]),
    ]
)


def main(path):
    totals = OrderedDict((k, 0) for k in RULES)
    totals.update((k, 0) for k in CALLERS)
    totals["other (start-up, allocator, libc)"] = 0
    for line in open(path):
        stack, _, count = line.rstrip().rpartition(" ")
        frames = stack.split(";")[::-1]  # leaf first
        n = int(count)
        # The first frame (from the leaf) that matches any rule decides.
        best = next((name for name, pats in CALLERS.items()
                     if any(p in stack for p in pats)), None)
        for f in frames if best is None else []:
            for name, pats in RULES.items():
                if any(p in f for p in pats):
                    best = name
                    break
            if best:
                break
        totals[best or "other (start-up, allocator, libc)"] += n
    total = sum(totals.values())
    plant = sum(v for k, v in totals.items() if k in list(RULES)[:9])
    print(f"| what | share of samples |\n|---|---|")
    for k, v in totals.items():
        print(f"| {k} | {100.0 * v / total:.1f} % |")
    print(f"| **plant step in all** | **{100.0 * plant / total:.1f} %** |")


# Who the constraint work is for: any frame of the stack (root to leaf) naming it.
OWNERS = OrderedDict(
    [
        ("impulse joints between two rigid bodies",
         ["JointConstraintBuilder", "JointConstraint<"]),
        ("impulse joints on a multibody link (the parallelogram's rods, the θ3 stop)",
         ["JointGenericExternalConstraintBuilder", "GenericJointConstraint"]),
        ("multibody joint limits and motors", ["JointGenericInternalConstraintBuilder"]),
        ("multibody mass matrix", ["update_mass_matrix"]),
        ("contacts", ["contact_constraint", "narrow_phase"]),
    ]
)


def owners(path):
    totals = OrderedDict((k, 0) for k in OWNERS)
    total = 0
    for line in open(path):
        stack, _, count = line.rstrip().rpartition(" ")
        n = int(count)
        total += n
        for name, pats in OWNERS.items():
            if any(p in stack for p in pats):
                totals[name] += n
                break
    print("\n| constraint work for | share of samples |\n|---|---|")
    for k, v in totals.items():
        print(f"| {k} | {100.0 * v / total:.1f} % |")


if __name__ == "__main__":
    main(sys.argv[1])
    owners(sys.argv[1])
