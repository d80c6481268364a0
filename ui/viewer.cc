#include "ui/viewer.h"

#include <QVTKOpenGLNativeWidget.h>

#include <QApplication>
#include <QSurfaceFormat>
#include <QTimer>

#include "ui/main_window.h"

namespace semap::ui {

int RunViewer(int argc, char** argv, const ViewerOptions& options) {
  // Must precede the QApplication so that every GL context VTK makes has this format.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("semap viewer");
  MainWindow window;
  window.show();
  if (!options.path.empty() && !window.OpenPath(QString::fromStdString(options.path)) &&
      !options.screenshot.empty()) {
    return 1;
  }
  if (options.frame >= 0) window.ShowFrame(options.frame);
  if (!options.tab.empty()) window.ShowTab(QString::fromStdString(options.tab));
  if (!options.screenshot.empty()) {
    // After the event loop has laid out and drawn the window once (the GL views need it) and
    // the layers read in the background have arrived.
    auto* poll = new QTimer(&window);
    QObject::connect(poll, &QTimer::timeout, &window, [&window, &options, poll] {
      if (window.Loading()) return;
      poll->stop();
      QTimer::singleShot(500, &window, [&window, &options] {
        const bool ok = window.SaveScreenshot(QString::fromStdString(options.screenshot));
        QApplication::exit(ok ? 0 : 1);
      });
    });
    poll->start(1000);
  }
  return QApplication::exec();
}

}  // namespace semap::ui
