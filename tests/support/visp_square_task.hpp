// The standard 4-point task written with ViSP, as its tutorials write it
// (tutorial-ibvs-4pts*.cpp: cdMo, cMo and the square of scenes/common/
// square_world.yaml): a vpServo over four vpFeaturePoint, the camera a
// vpSimulatorCamera (wMc <- wMc exp(v dt)). The reference the ViSP parity
// test and the ViSP benchmarks run; only built where ViSP is installed
// (cmake/ViSPReference.cmake).
#pragma once

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMath.h>
#include <visp3/core/vpPoint.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

namespace servosim::test {

class VispSquareTask {
 public:
  // The task with ViSP's interaction matrix `type`, the camera at its initial
  // pose, s* from the desired pose. The gain is the caller's (task.setLambda).
  VispSquareTask(vpServo::vpServoIteractionMatrixType type, double period) {
    const vpHomogeneousMatrix cdMo(0, 0, 0.75, 0, 0, 0);
    const vpHomogeneousMatrix cMo(0.15, -0.1, 1.0, vpMath::rad(10), vpMath::rad(-10), vpMath::rad(50));
    point_[0].setWorldCoordinates(-0.1, -0.1, 0);
    point_[1].setWorldCoordinates(0.1, -0.1, 0);
    point_[2].setWorldCoordinates(0.1, 0.1, 0);
    point_[3].setWorldCoordinates(-0.1, 0.1, 0);
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(type);
    for (unsigned i = 0; i < 4; ++i) {
      point_[i].track(cdMo);
      vpFeatureBuilder::create(pd_[i], point_[i]);
      point_[i].track(cMo);
      vpFeatureBuilder::create(p_[i], point_[i]);
      task.addFeature(p_[i], pd_[i]);
    }
    robot.setSamplingTime(period);
    wMo_ = robot.getPosition() * cMo;
  }
  VispSquareTask(const VispSquareTask&) = delete;  // vpServo points into p_ and pd_
  VispSquareTask& operator=(const VispSquareTask&) = delete;

  // The features of the camera's pose now; returns that pose, cMo.
  vpHomogeneousMatrix track() {
    const vpHomogeneousMatrix cMo = robot.getPosition().inverse() * wMo_;
    for (unsigned i = 0; i < 4; ++i) {
      point_[i].track(cMo);
      vpFeatureBuilder::create(p_[i], point_[i]);
    }
    return cMo;
  }

  vpServo task;
  vpSimulatorCamera robot;

 private:
  vpPoint point_[4];
  vpFeaturePoint p_[4], pd_[4];
  vpHomogeneousMatrix wMo_;
};

}  // namespace servosim::test
